// A roscpp turtlesim client, as a gtest rostest against headless_turtlesim.
//
// It uses turtlesim's interface the way turtlesim's C++ tutorials do (global services reset,
// spawn, kill; per turtle teleport_absolute, teleport_relative, set_pen; cmd_vel published
// while pose is read, from a ros::Timer), compiled against the workspace's generated turtlesim
// headers, and checks what a turtlesim user relies on: reset's turtle1 at the centre, spawn's
// names and errors, kill, the order of a relative teleport (turn, then move), one cmd_vel
// moving the turtle in 16 ms steps for its 1 s timeout, holonomic linear.y, the wall clamp,
// the pen through color_sensor, and a closed loop that reaches its point.
//
// Works on the simulator's simulated time (/use_sim_time true) and on wall time; every wait
// has a wall-clock deadline, so a stopped simulator fails the test instead of hanging it.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <geometry_msgs/Twist.h>
#include <ros/ros.h>
#include <std_srvs/Empty.h>
#include <turtlesim/Color.h>
#include <turtlesim/Kill.h>
#include <turtlesim/Pose.h>
#include <turtlesim/SetPen.h>
#include <turtlesim/Spawn.h>
#include <turtlesim/TeleportAbsolute.h>
#include <turtlesim/TeleportRelative.h>

namespace
{
// turtlesim's constants (turtle_frame.cpp, turtle.h): what a client can rely on.
const double kWorld = (500.0 - 1.0) / 45.0;   // 11.088889 m
const double kCentre = kWorld / 2.0;          // 5.544445 m: reset's turtle1
const double kStep = 0.016;                   // s, fixed integration step
const double kPi = 3.14159265;                // turtlesim's PI
const double kPoseTol = 1e-4;                 // m or rad: Pose is float32
const double kWall = 30.0;                    // s of wall time any single wait may take

using Clock = std::chrono::steady_clock;

double angleDiff(double a, double b)
{
  return std::remainder(a - b, 2.0 * M_PI);
}

// Every message received on one topic, and a wait for a condition on them.
template <class Msg>
class Log
{
public:
  Log(ros::NodeHandle& nh, const std::string& topic)
  {
    sub_ = nh.subscribe<Msg>(topic, 1000, &Log::onMessage, this);
  }

  // The subscription goes first: the members are destroyed in reverse order, so without this the
  // mutex and the condition variable went while the spinner thread could still be in onMessage
  // (a segfault, exit -11, seen once in make test: a pose of turtle1 at the end of a test).
  // shutdown() returns once no callback of it runs.
  ~Log() { sub_.shutdown(); }

  // Waits (wall clock) until pred(messages) holds; false at the deadline.
  bool waitFor(const std::function<bool(const std::vector<Msg>&)>& pred, double seconds = kWall)
  {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_until(lock, Clock::now() + std::chrono::duration<double>(seconds),
                          [&] { return pred(messages_); });
  }

  // The message after the first `n` (waits for it); false if none came in time.
  bool next(size_t n, Msg* out, double seconds = kWall)
  {
    if (!waitFor([n](const std::vector<Msg>& m) { return m.size() > n; }, seconds))
      return false;
    std::lock_guard<std::mutex> lock(mutex_);
    *out = messages_[n];
    return true;
  }

  size_t size()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.size();
  }

  std::vector<Msg> since(size_t n)
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::vector<Msg>(messages_.begin() + std::min(n, messages_.size()), messages_.end());
  }

  Msg last()
  {
    std::lock_guard<std::mutex> lock(mutex_);
    return messages_.back();
  }

private:
  void onMessage(const typename Msg::ConstPtr& msg)
  {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      messages_.push_back(*msg);
    }
    cv_.notify_all();
  }

  ros::Subscriber sub_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::vector<Msg> messages_;
};

using PoseLog = Log<turtlesim::Pose>;

class TurtlesimClient : public ::testing::Test
{
protected:
  void SetUp() override
  {
    ASSERT_TRUE(ros::service::waitForService("reset", ros::Duration(kWall)));
    std_srvs::Empty empty;
    ASSERT_TRUE(ros::service::call("reset", empty));
  }

  // Spawns `name` at (x, y, theta) and waits for its first pose there.
  std::unique_ptr<PoseLog> spawn(const std::string& name, double x, double y, double theta)
  {
    turtlesim::Spawn s;
    s.request.x = x;
    s.request.y = y;
    s.request.theta = theta;
    s.request.name = name;
    EXPECT_TRUE(ros::service::call("spawn", s)) << name;
    EXPECT_EQ(s.response.name, name);
    std::unique_ptr<PoseLog> log(new PoseLog(nh_, name + "/pose"));
    EXPECT_TRUE(log->waitFor([&](const std::vector<turtlesim::Pose>& p) {
      return !p.empty() && std::hypot(p.back().x - x, p.back().y - y) < kPoseTol;
    })) << "no pose of " << name << " at (" << x << ", " << y << ")";
    return log;
  }

  // Waits until the turtle has held still for `still` poses after having moved; returns the
  // poses from `from` on (empty on timeout).
  std::vector<turtlesim::Pose> waitMovedAndStopped(PoseLog& log, size_t from, size_t still = 10)
  {
    bool ok = log.waitFor([&](const std::vector<turtlesim::Pose>& p) {
      if (p.size() < from + still + 1)
        return false;
      bool moved = false;
      for (size_t k = from; k < p.size(); ++k)
        moved = moved || p[k].linear_velocity > 0 || p[k].angular_velocity != 0;
      if (!moved)
        return false;
      for (size_t k = p.size() - still; k < p.size(); ++k)
        if (p[k].linear_velocity != 0 || p[k].angular_velocity != 0)
          return false;
      return true;
    });
    return ok ? log.since(from) : std::vector<turtlesim::Pose>();
  }

  ros::NodeHandle nh_;
};

TEST_F(TurtlesimClient, ResetLeavesTurtle1AloneAtTheCentre)
{
  std::unique_ptr<PoseLog> extra = spawn("extra", 1.0, 1.0, 0.0);
  std_srvs::Empty empty;
  ASSERT_TRUE(ros::service::call("reset", empty));
  PoseLog turtle1(nh_, "turtle1/pose");
  turtlesim::Pose p;
  ASSERT_TRUE(turtle1.next(0, &p));
  EXPECT_NEAR(p.x, kCentre, kPoseTol);
  EXPECT_NEAR(p.y, kCentre, kPoseTol);
  EXPECT_NEAR(p.theta, 0.0, kPoseTol);
  // the spawned turtle is gone, and its services with it
  auto deadline = Clock::now() + std::chrono::duration<double>(kWall);
  while (ros::service::exists("extra/set_pen", false) && Clock::now() < deadline)
    ros::WallDuration(0.1).sleep();
  EXPECT_FALSE(ros::service::exists("extra/set_pen", false));
  turtlesim::Kill kill;
  kill.request.name = "extra";
  EXPECT_FALSE(ros::service::call("kill", kill));
}

TEST_F(TurtlesimClient, SpawnNamesAndErrorsAndKill)
{
  std::unique_ptr<PoseLog> log = spawn("cpp_turtle", 2.0, 3.0, 0.5);
  turtlesim::Pose p = log->last();
  EXPECT_NEAR(p.theta, 0.5, kPoseTol);

  turtlesim::Spawn dup;
  dup.request.x = 4.0;
  dup.request.y = 4.0;
  dup.request.name = "cpp_turtle";
  EXPECT_FALSE(ros::service::call("spawn", dup)) << "a second turtle named cpp_turtle";

  turtlesim::Spawn unnamed;   // an empty name: turtle{++counter}; reset left turtle1
  unnamed.request.x = 6.0;
  unnamed.request.y = 6.0;
  ASSERT_TRUE(ros::service::call("spawn", unnamed));
  EXPECT_EQ(unnamed.response.name, "turtle2");

  turtlesim::Kill kill;
  kill.request.name = "turtle2";
  EXPECT_TRUE(ros::service::call("kill", kill));
  EXPECT_FALSE(ros::service::call("kill", kill)) << "killed turtle2 twice";
  turtlesim::Spawn again;     // the counter is not decremented by kill
  again.request.x = 7.0;
  again.request.y = 7.0;
  ASSERT_TRUE(ros::service::call("spawn", again));
  EXPECT_EQ(again.response.name, "turtle3");
}

TEST_F(TurtlesimClient, TeleportAbsoluteThenRelativeTurnsFirst)
{
  std::unique_ptr<PoseLog> log = spawn("cpp_turtle", 2.0, 3.0, 0.0);
  turtlesim::TeleportAbsolute abs;
  abs.request.x = 3.0;
  abs.request.y = 4.0;
  abs.request.theta = M_PI / 2;
  ASSERT_TRUE(ros::service::call("cpp_turtle/teleport_absolute", abs));
  ASSERT_TRUE(log->waitFor([](const std::vector<turtlesim::Pose>& p) {
    return std::hypot(p.back().x - 3.0, p.back().y - 4.0) < kPoseTol;
  }));
  EXPECT_NEAR(log->last().theta, M_PI / 2, kPoseTol);

  // turn by -pi/2 (to heading 0), then 1 m along the new heading: (4, 4)
  turtlesim::TeleportRelative rel;
  rel.request.linear = 1.0;
  rel.request.angular = -M_PI / 2;
  ASSERT_TRUE(ros::service::call("cpp_turtle/teleport_relative", rel));
  ASSERT_TRUE(log->waitFor([](const std::vector<turtlesim::Pose>& p) {
    return std::hypot(p.back().x - 4.0, p.back().y - 4.0) < kPoseTol;
  })) << "at (" << log->last().x << ", " << log->last().y << ")";
  EXPECT_NEAR(log->last().theta, 0.0, kPoseTol);

  // a half turn wraps into [-PI, PI) as turtlesim normalises: heading -PI, 2 m back to (2, 4)
  rel.request.linear = 2.0;
  rel.request.angular = kPi;
  ASSERT_TRUE(ros::service::call("cpp_turtle/teleport_relative", rel));
  ASSERT_TRUE(log->waitFor([](const std::vector<turtlesim::Pose>& p) {
    return std::hypot(p.back().x - 2.0, p.back().y - 4.0) < kPoseTol;
  }));
  EXPECT_LT(log->last().theta, 0.0);
  EXPECT_NEAR(std::fabs(log->last().theta), kPi, kPoseTol);
}

// One cmd_vel: the turtle moves along its heading in steps of v * 16 ms until the 1 s command
// timeout, 62 or 63 steps (fewer on wall time when ticks are late: turtlesim does not catch up).
TEST_F(TurtlesimClient, OneCommandMovesInSixteenMillisecondStepsForOneSecond)
{
  const double heading = 0.6;
  const double v = 1.0;
  std::unique_ptr<PoseLog> log = spawn("cpp_turtle", 2.0, 2.0, heading);
  ros::Publisher cmd = nh_.advertise<geometry_msgs::Twist>("cpp_turtle/cmd_vel", 1);
  ASSERT_TRUE(log->waitFor([&](const std::vector<turtlesim::Pose>&) { return cmd.getNumSubscribers() > 0; }));
  size_t from = log->size();
  turtlesim::Pose start = log->last();
  geometry_msgs::Twist t;
  t.linear.x = v;
  cmd.publish(t);
  std::vector<turtlesim::Pose> poses = waitMovedAndStopped(*log, from);
  ASSERT_FALSE(poses.empty()) << "the turtle did not move and stop";

  turtlesim::Pose prev = start;
  for (const turtlesim::Pose& p : poses)
  {
    double d = std::hypot(p.x - prev.x, p.y - prev.y);
    // whole steps only (a pose can be lost on wall time, where turtlesim's queue is 1)
    double steps = d / (v * kStep);
    EXPECT_NEAR(steps, std::round(steps), 0.01) << "a move of " << d << " m";
    if (d > 0)
    {
      EXPECT_NEAR(angleDiff(std::atan2(p.y - prev.y, p.x - prev.x), heading), 0.0, 1e-3);
      EXPECT_NEAR(p.linear_velocity, v, kPoseTol);
    }
    EXPECT_NEAR(p.theta, heading, kPoseTol);
    prev = p;
  }
  const turtlesim::Pose& end = poses.back();
  double total = std::hypot(end.x - start.x, end.y - start.y);
  double steps = total / (v * kStep);
  ROS_INFO("one cmd_vel of %.1f m/s: %.4f m in %.2f steps of 16 ms (%s time)", v, total, steps,
           ros::Time::isSimTime() ? "simulated" : "wall");
  EXPECT_NEAR(steps, std::round(steps), 0.05);
  EXPECT_LE(std::round(steps), 63.0) << total << " m: longer than the 1 s timeout";
  bool sim_time = ros::Time::isSimTime();
  EXPECT_GE(std::round(steps), sim_time ? 62.0 : 30.0) << total << " m: stopped before the 1 s timeout";
  EXPECT_EQ(end.linear_velocity, 0.0);
}

TEST_F(TurtlesimClient, TurnsAndStrafesAsNoeticDoes)
{
  std::unique_ptr<PoseLog> log = spawn("cpp_turtle", 5.0, 5.0, 0.0);
  ros::Publisher cmd = nh_.advertise<geometry_msgs::Twist>("cpp_turtle/cmd_vel", 1);
  ASSERT_TRUE(log->waitFor([&](const std::vector<turtlesim::Pose>&) { return cmd.getNumSubscribers() > 0; }));

  // angular.z alone: a turn on the spot, 16 ms of it per step
  size_t from = log->size();
  geometry_msgs::Twist turn;
  turn.angular.z = 1.0;
  cmd.publish(turn);
  std::vector<turtlesim::Pose> poses = waitMovedAndStopped(*log, from);
  ASSERT_FALSE(poses.empty());
  double turned = poses.back().theta;
  EXPECT_NEAR(turned / kStep, std::round(turned / kStep), 0.01);
  EXPECT_LE(turned, 63 * kStep + kPoseTol);
  EXPECT_GE(turned, (ros::Time::isSimTime() ? 62 : 30) * kStep - kPoseTol);
  EXPECT_NEAR(poses.back().x, 5.0, kPoseTol);
  EXPECT_NEAR(poses.back().y, 5.0, kPoseTol);

  // linear.y (holonomic since 0.10.2): sideways, to the turtle's left
  from = log->size();
  turtlesim::Pose before = log->last();
  geometry_msgs::Twist strafe;
  strafe.linear.y = 0.5;
  cmd.publish(strafe);
  poses = waitMovedAndStopped(*log, from);
  ASSERT_FALSE(poses.empty());
  double dx = poses.back().x - before.x, dy = poses.back().y - before.y;
  EXPECT_NEAR(angleDiff(std::atan2(dy, dx), before.theta + M_PI / 2), 0.0, 1e-3);
  EXPECT_NEAR(poses.back().theta, before.theta, kPoseTol);
}

TEST_F(TurtlesimClient, TheWallClampsTheTurtle)
{
  std::unique_ptr<PoseLog> log = spawn("cpp_turtle", 10.9, 5.0, 0.0);
  ros::Publisher cmd = nh_.advertise<geometry_msgs::Twist>("cpp_turtle/cmd_vel", 1);
  ASSERT_TRUE(log->waitFor([&](const std::vector<turtlesim::Pose>&) { return cmd.getNumSubscribers() > 0; }));
  size_t from = log->size();
  geometry_msgs::Twist t;
  t.linear.x = 2.0;
  cmd.publish(t);
  std::vector<turtlesim::Pose> poses = waitMovedAndStopped(*log, from);
  ASSERT_FALSE(poses.empty());
  for (const turtlesim::Pose& p : poses)
    EXPECT_LE(p.x, kWorld + kPoseTol);
  EXPECT_NEAR(poses.back().x, kWorld, kPoseTol);
  EXPECT_NEAR(poses.back().y, 5.0, kPoseTol);
}

// The tutorials' loop: a ros::Timer at turtlesim's 16 ms reads the latest pose and publishes
// cmd_vel. Here it steers to a point with the pen set red and wide; the trail is then read back
// through color_sensor, and a spot never drawn on has the background colour.
TEST_F(TurtlesimClient, ClosedLoopReachesItsPointAndThePenDraws)
{
  const double gx = 8.0, gy = 7.5;
  std::unique_ptr<PoseLog> log = spawn("cpp_turtle", 2.0, 2.0, 0.0);
  Log<turtlesim::Color> color(nh_, "cpp_turtle/color_sensor");
  turtlesim::SetPen pen;
  pen.request.r = 255;
  pen.request.g = 0;
  pen.request.b = 0;
  pen.request.width = 5;
  ASSERT_TRUE(ros::service::call("cpp_turtle/set_pen", pen));

  ros::Publisher cmd = nh_.advertise<geometry_msgs::Twist>("cpp_turtle/cmd_vel", 1);
  std::atomic<bool> arrived(false);
  ros::Timer timer = nh_.createTimer(ros::Duration(kStep), [&](const ros::TimerEvent&) {
    turtlesim::Pose p = log->last();
    double dx = gx - p.x, dy = gy - p.y;
    double dist = std::hypot(dx, dy);
    geometry_msgs::Twist t;
    if (dist < 0.05)
    {
      arrived = true;
    }
    else
    {
      double err = angleDiff(std::atan2(dy, dx), p.theta);
      t.angular.z = 4.0 * err;
      t.linear.x = std::fabs(err) < 0.5 ? std::min(1.5, 1.5 * dist) : 0.0;
    }
    cmd.publish(t);
  });
  ASSERT_TRUE(log->waitFor([&](const std::vector<turtlesim::Pose>&) { return arrived.load(); }, 120.0))
      << "not at (" << gx << ", " << gy << "): at (" << log->last().x << ", " << log->last().y << ")";
  timer.stop();
  turtlesim::Pose end = log->last();
  EXPECT_LT(std::hypot(end.x - gx, end.y - gy), 0.1);

  // pen up, back onto the trail where it had come halfway: the sensor sees red
  pen.request.off = 1;
  ASSERT_TRUE(ros::service::call("cpp_turtle/set_pen", pen));
  std::vector<turtlesim::Pose> path = log->since(0);
  const double half = std::hypot(gx - 2.0, gy - 2.0) / 2;
  turtlesim::Pose mid = *std::min_element(path.begin(), path.end(), [&](const turtlesim::Pose& a, const turtlesim::Pose& b) {
    return std::fabs(std::hypot(a.x - 2.0, a.y - 2.0) - half) < std::fabs(std::hypot(b.x - 2.0, b.y - 2.0) - half);
  });
  turtlesim::TeleportAbsolute abs;
  abs.request.x = mid.x;
  abs.request.y = mid.y;
  abs.request.theta = 0.0;
  ASSERT_TRUE(ros::service::call("cpp_turtle/teleport_absolute", abs));
  auto at = [](double x, double y) {
    return [x, y](const std::vector<turtlesim::Pose>& p) { return std::hypot(p.back().x - x, p.back().y - y) < kPoseTol; };
  };
  ASSERT_TRUE(log->waitFor(at(mid.x, mid.y)));
  size_t n = color.size();
  turtlesim::Color c;
  ASSERT_TRUE(color.next(n + 2, &c));   // a reading taken there, after the teleport's tick
  EXPECT_EQ(int(c.r), 255);
  EXPECT_EQ(int(c.g), 0);
  EXPECT_EQ(int(c.b), 0);

  abs.request.x = 1.0;   // never drawn on
  abs.request.y = 10.0;
  ASSERT_TRUE(ros::service::call("cpp_turtle/teleport_absolute", abs));
  ASSERT_TRUE(log->waitFor(at(1.0, 10.0)));
  n = color.size();
  ASSERT_TRUE(color.next(n + 2, &c));
  EXPECT_EQ(int(c.r), 69);   // turtlesim's background (~background_r/g/b defaults)
  EXPECT_EQ(int(c.g), 86);
  EXPECT_EQ(int(c.b), 255);
}
}  // namespace

int main(int argc, char** argv)
{
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "turtlesim_cpp_client");
  ros::AsyncSpinner spinner(2);   // callbacks (poses, the timer) beside the test's waits
  spinner.start();
  int result = RUN_ALL_TESTS();
  spinner.stop();
  ros::shutdown();
  return result;
}
