// The stream message (docs/streaming.md) and the security helpers.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "armtrack/core/sample.hpp"
#include "armtrack/live/bounded_queue.hpp"
#include "armtrack/live/frame.hpp"
#include "armtrack/live/security.hpp"

namespace armtrack::live {
namespace {

TEST(PoseMessage, NamesFrameOrderAndCarriesEveryField) {
  LiveFrame f;
  f.seq = 42;
  f.counter = 1042;
  f.pose.t = 10.4;
  f.pose.upper_arm = Quat(0.9, 0.1, 0.2, 0.3).normalized();
  f.pose.elbow = Vec3(0.01, 0.02, -0.3);
  f.pose.hook = Vec3(0.1, 0.3, -0.4);
  f.pose.hook_open_mm = 12.5;
  f.pose.calibration = arm::CalibrationState::kElbowCycles;
  f.pose.calibration_progress = 0.5;
  f.imu[1] = {true, Vec3(0.1, 0.2, 0.3), Vec3(0, 0, 9.81), kNaN};
  f.link.state = "streaming";
  f.link.lost = 3;
  f.received = std::chrono::steady_clock::now() - std::chrono::milliseconds(2);
  const auto m = nlohmann::json::parse(encode_pose_message(f, std::chrono::steady_clock::now()));
  EXPECT_EQ(m["type"], "pose");
  EXPECT_EQ(m["v"], kStreamVersion);
  EXPECT_EQ(m["seq"], 42);
  EXPECT_EQ(m["counter"], 1042);
  EXPECT_EQ(m["t"], 10.4);
  EXPECT_EQ(m["frame"], "body");
  EXPECT_EQ(m["quat_order"], "wxyz");
  EXPECT_EQ(m["segments"]["upper_arm"]["q"][0].get<double>(), f.pose.upper_arm.w());
  EXPECT_EQ(m["segments"]["upper_arm"]["q"][3].get<double>(), f.pose.upper_arm.z());
  EXPECT_EQ(m["joints"]["elbow"][2].get<double>(), -0.3);
  EXPECT_EQ(m["joints"]["hook"][1].get<double>(), 0.3);
  EXPECT_EQ(m["hook_open_mm"], 12.5);
  EXPECT_EQ(m["calibration"]["state"], "elbow_cycles");
  EXPECT_EQ(m["calibration"]["progress"], 0.5);
  EXPECT_FALSE(m["imu"].contains("upper_arm"));
  EXPECT_TRUE(m["imu"]["forearm"]["temp_c"].is_null());
  EXPECT_EQ(m["link"]["lost"], 3);
  EXPECT_GE(m["latency_ms"].get<double>(), 2.0);
  EXPECT_TRUE(m.contains("angles_rad"));
  EXPECT_EQ(m["tracking"], "free_space");
  // The one-IMU board: the mode is named, the unobserved angles are null.
  f.pose.mode = arm::TrackingMode::kTableTop;
  f.pose.joints.shoulder_elevation = kNaN;
  const auto t = nlohmann::json::parse(encode_pose_message(f, std::chrono::steady_clock::now()));
  EXPECT_EQ(t["tracking"], "table_top");
  EXPECT_TRUE(t["angles_rad"]["shoulder_elevation"].is_null());
}

TEST(HelloMessage, DescribesTheSession) {
  SessionInfo info;
  info.rate_hz = 100;
  info.session_id = "abc";
  const auto m = nlohmann::json::parse(encode_hello_message(info, true));
  EXPECT_EQ(m["type"], "hello");
  EXPECT_EQ(m["read_only"], true);
  EXPECT_EQ(m["segments"]["forearm"]["length_m"], 0.33);
}

TEST(Security, TokensAreRandomHex) {
  const auto a = random_token(16);
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, random_token(16));
  EXPECT_TRUE(secrets_equal(a, a));
  EXPECT_FALSE(secrets_equal(a, a.substr(1)));
  EXPECT_FALSE(secrets_equal(a, std::string(32, '0')));
}

TEST(Security, QueryCookieAndPaths) {
  EXPECT_EQ(query_parameter("/x?a=1&token=ab%20c", "token").value(), "ab c");
  EXPECT_FALSE(query_parameter("/x?tokens=1", "token").has_value());
  EXPECT_EQ(cookie_value("a=1; armtrack_token=zz", "armtrack_token").value(), "zz");
  EXPECT_EQ(safe_request_path("/vendor/three/build/three.module.js?x=1").value(),
            "/vendor/three/build/three.module.js");
  for (const char* bad :
       {"/../x", "/a/../../x", "/%2e%2e/x", "x", "/a//b", "/a\\b", "/%00", "/%4"}) {
    EXPECT_FALSE(safe_request_path(bad).has_value()) << bad;
  }
  EXPECT_TRUE(is_loopback_address("127.0.0.1"));
  EXPECT_TRUE(is_loopback_address("::1"));
  EXPECT_FALSE(is_loopback_address("0.0.0.0"));
  EXPECT_FALSE(is_loopback_address("192.168.1.2"));
}

TEST(BoundedQueue, DropsTheOldestWhenFullAndNeverBlocks) {
  BoundedQueue<int> q(3);
  for (int i = 0; i < 5; ++i) q.push(i);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(0)).value(), 2);
  q.close();
  EXPECT_EQ(q.pop(std::chrono::milliseconds(0)).value(), 3);
  EXPECT_EQ(q.pop(std::chrono::milliseconds(0)).value(), 4);
  EXPECT_FALSE(q.pop(std::chrono::milliseconds(0)).has_value());
}

}  // namespace
}  // namespace armtrack::live
