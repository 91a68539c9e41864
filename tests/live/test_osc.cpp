// live::OscSink: one bundle per frame, armtrack addresses in the body frame and VMC bones in
// Unity's frame, received by a liblo server on a loopback port.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <lo/lo.h>

#include <chrono>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "armtrack/live/osc_sink.hpp"

namespace armtrack::live {
namespace {

using namespace std::chrono_literals;

struct Received {
  std::mutex mutex;
  std::multimap<std::string, std::vector<double>> floats;
  std::multimap<std::string, std::string> strings;
};

int on_message(const char* path, const char* types, lo_arg** argv, int argc, lo_message,
               void* user) {
  auto* r = static_cast<Received*>(user);
  std::vector<double> f;
  std::string s;
  // liblo's arguments sit at 4-byte offsets in the packet: read them by memcpy, not through the
  // lo_arg union (8-byte aligned members; UBSan).
  auto read = [&](int i, auto v) {
    std::memcpy(&v, argv[i], sizeof v);
    return v;
  };
  for (int i = 0; i < argc; ++i) {
    if (types[i] == 'f') f.push_back(read(i, float{}));
    if (types[i] == 'd') f.push_back(read(i, double{}));
    if (types[i] == 'i') f.push_back(read(i, std::int32_t{}));
    if (types[i] == 'h') f.push_back(static_cast<double>(read(i, std::int64_t{})));
    if (types[i] == 's') s = reinterpret_cast<const char*>(argv[i]);
  }
  std::lock_guard lock(r->mutex);
  const std::string key = s.empty() ? std::string(path) : std::string(path) + ":" + s;
  r->floats.emplace(key, f);
  return 0;
}

TEST(OscSink, SendsArmtrackAndVmcMessages) {
  Received r;
  lo_server_thread st = lo_server_thread_new_with_proto(nullptr, LO_UDP, nullptr);  // any free port
  ASSERT_NE(st, nullptr);
  lo_server_thread_add_method(st, nullptr, nullptr, on_message, &r);
  lo_server_thread_start(st);
  const int port = lo_server_thread_get_port(st);

  OscSettings s;
  s.port = static_cast<std::uint16_t>(port);
  OscSink sink(s);
  LiveFrame f;
  f.seq = 7;
  f.pose.t = 1.5;
  f.pose.upper_arm = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitX()));
  f.pose.forearm = f.pose.upper_arm * Quat(Eigen::AngleAxisd(1.0, Vec3::UnitX()));
  f.pose.elbow = Vec3(0.0, 0.1, -0.28);
  f.pose.hook_open_mm = 33.0;
  sink.publish(f, nullptr);
  for (int i = 0; i < 100; ++i) {
    {
      std::lock_guard lock(r.mutex);
      if (r.floats.count("/VMC/Ext/Bone/Pos:RightLowerArm")) break;
    }
    std::this_thread::sleep_for(20ms);
  }
  lo_server_thread_stop(st);
  lo_server_thread_free(st);
  EXPECT_EQ(sink.sent(), 1u);
  std::lock_guard lock(r.mutex);
  ASSERT_EQ(r.floats.count("/armtrack/upper_arm/quat"), 1u);
  const auto q = r.floats.find("/armtrack/upper_arm/quat")->second;
  ASSERT_EQ(q.size(), 4u);
  EXPECT_NEAR(q[0], std::cos(0.25), 1e-6);
  EXPECT_NEAR(q[1], std::sin(0.25), 1e-6);
  EXPECT_NEAR(r.floats.find("/armtrack/hook_open_mm")->second.at(0), 33.0, 1e-6);
  EXPECT_EQ(r.floats.find("/armtrack/frame")->second.at(0), 7.0);
  // VMC: the forearm relative to the upper arm (1 rad about body x), Unity (x, y, z, w).
  const auto lower = r.floats.find("/VMC/Ext/Bone/Pos:RightLowerArm")->second;
  ASSERT_EQ(lower.size(), 7u);
  EXPECT_NEAR(lower[3], -std::sin(0.5), 1e-6);  // body x → Unity x, handedness flips the sign
  EXPECT_NEAR(lower[4], 0.0, 1e-6);
  EXPECT_NEAR(lower[5], 0.0, 1e-6);
  EXPECT_NEAR(lower[6], std::cos(0.5), 1e-6);
  EXPECT_EQ(r.floats.count("/VMC/Ext/OK"), 1u);
}

TEST(OscSink, UnityConversionKeepsVectorsConsistent) {
  // Rotating a body vector then converting equals converting then rotating in Unity's frame.
  const Quat q = Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized()));
  const Vec3 v(0.2, -0.4, 0.9);
  const Vec3 rotated = q * v;
  const auto u = to_unity_xyzw(q);
  // Unity's Quaternion * Vector3 is the same formula as Eigen's, applied to Unity coordinates.
  const Quat qu(u[3], u[0], u[1], u[2]);
  const Vec3 vu(v.x(), v.z(), v.y());
  const Vec3 ru = qu * vu;
  EXPECT_NEAR(ru.x(), rotated.x(), 1e-12);
  EXPECT_NEAR(ru.y(), rotated.z(), 1e-12);
  EXPECT_NEAR(ru.z(), rotated.y(), 1e-12);
}

}  // namespace
}  // namespace armtrack::live
