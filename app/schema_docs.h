#pragma once

/// @file
/// The key tables of docs/scenario-format.md, generated from the configuration structs' field
/// declarations (their Serialize members), so that the documentation cannot drift from what the
/// loader reads. `ipsim schema-docs` prints them or rewrites the docs in place.

#include <string>

namespace ipsim::app {

/// The line before the generated tables in docs/scenario-format.md.
inline constexpr const char* kSchemaDocsBegin =
    "<!-- BEGIN GENERATED SCHEMA TABLES: edit the Serialize declarations, then run "
    "`ipsim schema-docs --write docs/scenario-format.md` -->";
/// The line after them.
inline constexpr const char* kSchemaDocsEnd = "<!-- END GENERATED SCHEMA TABLES -->";

/// The Markdown tables (key, type, unit, default, meaning) of every schema-declared section of a
/// scenario file, one per struct, nested structs after their parent.
std::string SchemaDocsMarkdown();

/// `document` with the text between kSchemaDocsBegin and kSchemaDocsEnd replaced by
/// SchemaDocsMarkdown(). Throws std::invalid_argument if the markers are missing or out of order.
std::string WithSchemaDocs(const std::string& document);

/// The text between the markers of `document` (excluding the marker lines), or "" without them.
std::string GeneratedPart(const std::string& document);

}  // namespace ipsim::app
