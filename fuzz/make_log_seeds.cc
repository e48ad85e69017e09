// Writes the seed corpus of interaction_log_fuzzer: a few tiny logs (3 x 2 pixels, 3 joints) that
// together hold every record type, both depth encodings, a log without the end-of-log record
// and one without records. Usage: make_log_seeds DIR. The committed seeds fuzz/corpus/
// interaction_log/*.log were written by it (in the fuzz build: build-fuzz/fuzz/make_log_seeds);
// the *_v1.log seeds are the same logs written by its format-1 version, which readers still
// read.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

#include "sensors/interaction_log.h"
#include "tests/tiny_log_header.h"

namespace {

using namespace ipsim::sensors;
namespace common = ipsim::common;

LogHeader Header(DepthEncoding encoding) {
  LogHeader h = ipsim::testing::TinyLogHeader();
  h.depth_encoding = encoding;
  h.metadata = "fuzz seed";
  h.robot = "{arm_urdf: /robots/wam7.urdf, q0: [0, 0.6, 0]}";
  return h;
}

common::RgbdFrame Frame(double time) {
  common::RgbdFrame f;
  f.time = time;
  f.width = 3;
  f.height = 2;
  for (int i = 0; i < 18; ++i) f.rgb.push_back(static_cast<std::uint8_t>(i * 14));
  f.depth_m = {1.0f, 0.5f, std::numeric_limits<float>::quiet_NaN(), 2.0f, 7.5f, 0.25f};
  return f;
}

common::ArmState Arm(double time) {
  common::ArmState a;
  a.time = time;
  a.q = Eigen::Vector3d(0.1, -0.2, 0.3);
  a.qdot = Eigen::Vector3d(0.0, 0.01, -0.02);
  a.torque = Eigen::Vector3d(1.0, 2.0, -3.0);
  return a;
}

void Write(const std::filesystem::path& path, DepthEncoding encoding, int steps, bool close) {
  LogWriter writer(path, Header(encoding));
  for (int i = 0; i < steps; ++i) {
    const double t = 0.1 * i;
    writer.Append(Arm(t));
    writer.Append(
        common::Wrench{t, Eigen::Vector3d(1.0, -2.0, 0.1 * i), Eigen::Vector3d(0.01, 0, -3)});
    if (i % 2 == 0) writer.Append(Frame(t));
    if (i == 1) writer.Append(HandCommandRecord{t, 0.5});
  }
  if (close) writer.Close();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_log_seeds DIR\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  Write(dir / "float32.log", DepthEncoding::kFloat32Metres, 3, true);
  Write(dir / "uint16.log", DepthEncoding::kUint16Millimetres, 3, true);
  Write(dir / "unclosed.log", DepthEncoding::kFloat32Metres, 2, false);
  Write(dir / "empty.log", DepthEncoding::kFloat32Metres, 0, true);
  return 0;
}
