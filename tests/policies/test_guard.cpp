// The learned policies' laser guard: the speed scale against a brute-force
// oracle, and the property it exists for (no collisions in tight scenes).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "../common/tight_scenes.hpp"
#include "mnav/core/scenario.hpp"
#include "mnav/core/simulation.hpp"
#include "mnav/policies/policies.hpp"
#include "assist.hpp"
#include "observation.hpp"

using namespace mnav;
using namespace mnav::policies;

namespace {

// End of the step with (s v, w) for dt in the robot frame (exact arc).
std::pair<double, double> end_of_step(double v, double w, double dt) {
  if (std::abs(w) < 1e-9) return {v * dt, 0.0};
  return {v / w * std::sin(w * dt), v / w * (1.0 - std::cos(w * dt))};
}

// Brute force: is the position t * d (t in [0, s]) within the allowed
// distance of any seen point? Sampled finely along the chord.
bool violates(const std::vector<float>& frame, const sensors::LaserConfig& cfg, double radius, double v, double w,
              double dt, double fraction, double s) {
  const sensors::Laser2D laser(cfg);
  const auto [dx, dy] = end_of_step(v, w, dt);
  for (std::uint32_t k = 0; k < cfg.beams; ++k) {
    if (frame[k] >= 1.0f) continue;
    const double r = frame[k] * cfg.range, a = laser.beam_angle(k);
    const double qx = r * std::cos(a), qy = r * std::sin(a);
    const double allowed = std::min(r, radius + std::max(0.01, (1.0 - fraction) * (r - radius)));
    for (int j = 1; j <= 200; ++j) {
      const double t = s * j / 200.0;
      if (std::hypot(qx - t * dx, qy - t * dy) < allowed - 1e-9) return true;
    }
  }
  return false;
}

}  // namespace

TEST(LaserGuard, ScaleIsSafeAndMaximalAgainstBruteForce) {
  sensors::LaserConfig cfg;
  cfg.beams = 64;
  cfg.range = 4.0;
  const LaserGuard guard(cfg);
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int limited = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<float> frame(cfg.beams, 1.0f);
    // A few nearby returns (0.13 - 0.6 m from the centre), the rest empty.
    const int hits = 1 + static_cast<int>(u(gen) * 6);
    for (int h = 0; h < hits; ++h) {
      const std::size_t k = static_cast<std::size_t>(u(gen) * cfg.beams) % cfg.beams;
      frame[k] = static_cast<float>((0.13 + 0.47 * u(gen)) / cfg.range);
    }
    const double v = u(gen) * 1.0, w = (2 * u(gen) - 1) * 1.0, dt = 0.1 + 0.4 * u(gen), f = 0.5;
    const double s = guard.scale(frame, 0.12, v, w, dt, f);
    ASSERT_GE(s, 0.0);
    ASSERT_LE(s, 1.0);
    EXPECT_FALSE(violates(frame, cfg, 0.12, v, w, dt, f, s * (1 - 1e-9))) << "trial " << trial;
    if (s < 1.0) {
      ++limited;
      EXPECT_TRUE(violates(frame, cfg, 0.12, v, w, dt, f, std::min(1.0, s + 0.02))) << "trial " << trial << " s " << s;
    }
  }
  EXPECT_GT(limited, 30);  // the random cases do exercise the limit
}

TEST(LaserGuard, HandComputedHeadOn) {
  // One return straight ahead at 0.52 m: gap 0.4 m for a 0.12 m robot, half of
  // it may be closed -> at most 0.2 m of the 0.5 m step (v 1, dt 0.5): s 0.4.
  sensors::LaserConfig cfg;
  cfg.beams = 3;  // -90, 0, +90 degrees
  const LaserGuard guard(cfg);
  const std::vector<float> frame = {1.0f, static_cast<float>(0.52 / cfg.range), 1.0f};
  EXPECT_NEAR(guard.scale(frame, 0.12, 1.0, 0.0, 0.5, 0.5), 0.4, 1e-6);
  EXPECT_EQ(guard.scale(frame, 0.12, 1.0, 0.0, 0.5, 0.0), 1.0);  // off
  EXPECT_EQ(guard.scale(frame, 0.12, 0.0, 0.5, 0.5, 0.5), 1.0);  // turning in place is never limited
  // Beside the robot only: moving forward does not approach it.
  const std::vector<float> side = {static_cast<float>(0.2 / cfg.range), 1.0f, 1.0f};
  EXPECT_EQ(guard.scale(side, 0.12, 1.0, 0.0, 0.1, 0.5), 1.0);
}

// The recovery's direction, by hand: 181 beams over 180 degrees (one per
// degree, -90 at beam 0), everything free but a wall 0.2 m away within 30
// degrees of the heading, and a robot of radius 0.12. The disc, kept 1 cm
// off every point (R = 0.13), passes a point at 0.2 m when the drive
// direction is more than asin(0.13 / 0.2) = 40.54 degrees from it, so the
// directions |a| >= 71 degrees are free to the laser's range; of the two
// nearest the heading the left one (+71) wins.
TEST(LaserGuard, OpenDirectionByHand) {
  sensors::LaserConfig cfg;
  cfg.beams = 181;
  cfg.range = 4.0;
  const LaserGuard guard(cfg);
  std::vector<float> frame(cfg.beams, 1.0f);
  for (int k = 60; k <= 120; ++k) frame[static_cast<std::size_t>(k)] = 0.05f;
  EXPECT_NEAR(guard.open_direction(frame, 0.12, 0.6), 71.0 * M_PI / 180.0, 1e-9);
  EXPECT_DOUBLE_EQ(guard.free_travel(frame, 0.12, 90 + 71), 4.0);
  EXPECT_LT(guard.free_travel(frame, 0.12, 90 + 70), 0.2);
  // Open straight ahead: straight ahead.
  std::fill(frame.begin(), frame.end(), 1.0f);
  EXPECT_NEAR(guard.open_direction(frame, 0.12, 0.6), 0.0, 1e-12);
  // Nothing open 0.6 m away: a half turn, by the side that sees farther.
  std::fill(frame.begin(), frame.end(), 0.1f / 4.0f);
  for (int k = 91; k < 181; ++k) frame[static_cast<std::size_t>(k)] = 0.15f / 4.0f;  // left (positive angles)
  EXPECT_EQ(guard.open_direction(frame, 0.12, 0.6), M_PI);
  for (int k = 0; k < 90; ++k) frame[static_cast<std::size_t>(k)] = 0.2f / 4.0f;  // now the right sees farther
  EXPECT_EQ(guard.open_direction(frame, 0.12, 0.6), -M_PI);
}

// free_travel against a brute-force oracle: the disc is moved along the
// beam's direction in 0.1 mm steps until some point it is approaching is
// within radius + 1 cm (random frames, every beam direction).
TEST(LaserGuard, FreeTravelMatchesSweptDisc) {
  sensors::LaserConfig cfg;
  cfg.beams = 90;
  cfg.range = 2.0;
  const LaserGuard guard(cfg);
  const sensors::Laser2D laser(cfg);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double radius = 0.12, R = radius + 0.01, step = 1e-4;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<float> frame(cfg.beams, 1.0f);
    for (auto& f : frame)
      if (u(rng) < 0.3) f = static_cast<float>(0.07 + 0.9 * u(rng));  // 0.14-2 m
    for (std::uint32_t k = 0; k < cfg.beams; k += 3) {
      const double ux = std::cos(laser.beam_angle(k)), uy = std::sin(laser.beam_angle(k));
      double oracle = cfg.range;
      for (double t = 0.0; t < cfg.range && oracle == cfg.range; t += step)
        for (std::uint32_t j = 0; j < cfg.beams; ++j) {
          if (frame[j] >= 1.0f) continue;
          const double r = frame[j] * cfg.range, qx = r * std::cos(laser.beam_angle(j)),
                       qy = r * std::sin(laser.beam_angle(j));
          const bool approaching = qx * ux + qy * uy > t;  // d/dt |q - t u| < 0
          if (approaching && std::hypot(qx - t * ux, qy - t * uy) < R) {
            oracle = t;
            break;
          }
        }
      EXPECT_NEAR(guard.free_travel(frame, radius, k), oracle, 2 * step) << "trial " << trial << " beam " << k;
    }
  }
}

// The case that made the recovery swept: a robot pressed (6 mm) against
// another at its front right, with the corridor free straight ahead. The
// old window test (smallest range within +-20 degrees) chose straight
// ahead, which approaches the other robot, so the guard held it and the
// two stayed locked. The swept choice leads away from the contact, and the
// guard lets the robot drive there.
TEST(LaserGuard, RecoveryLeadsAwayFromAContact) {
  sensors::LaserConfig cfg;  // 512 beams over 180 degrees to 4 m
  const LaserGuard guard(cfg);
  const sensors::Laser2D laser(cfg);
  const double radius = 0.12;
  // The other robot: centre at 45 degrees right, 2 radii + 6 mm away.
  const double ca = -M_PI / 4, cd = 2 * radius + 0.006, cx = cd * std::cos(ca), cy = cd * std::sin(ca);
  std::vector<float> frame(cfg.beams, 1.0f);
  for (std::uint32_t k = 0; k < cfg.beams; ++k) {
    const double ux = std::cos(laser.beam_angle(k)), uy = std::sin(laser.beam_angle(k));
    const double along = cx * ux + cy * uy, across2 = cx * cx + cy * cy - along * along;
    if (along > 0.0 && across2 < radius * radius)
      frame[k] = static_cast<float>((along - std::sqrt(radius * radius - across2)) / cfg.range);
  }
  ASSERT_GT(cx, 0.0);  // straight ahead approaches the contact
  EXPECT_EQ(guard.scale(frame, radius, 1.0, 0.0, 0.1, 0.25), 0.0);  // so the guard holds it there
  const double turn = guard.open_direction(frame, radius, 0.6);
  EXPECT_LE(std::cos(turn) * cx + std::sin(turn) * cy, 0.0) << "the chosen way approaches the contact";
  EXPECT_LT(std::abs(turn), M_PI) << "room everywhere but at the contact: no half turn";
}

// The property it is for: with the guard (on by default) the shipped local-drl never
// collides on the tight-space test scenes (jittered, several seeds).
TEST(LaserGuardStatistical, ShippedLocalDrlNeverCollidesInTightScenes) {
  ASSERT_FALSE(default_weights("local-drl").empty()) << "no shipped local-drl model";
  Registries reg;
  register_policies(reg);
  const auto res = mnav::tight::run_tight_scenes(reg, "local-drl", {}, 3, 0, 0.1);
  for (const auto& r : res) EXPECT_EQ(r.collided, 0) << r.scene;
}

// The goal approach's speed cap by hand (w_max = 1 rad/s, v_max = 1 m/s,
// within 0.5 m): goal abeam at 0.2 m, an arc of radius 0.1 m reaches it,
// v = 0.1; at 30 degrees, radius 0.2 / (2 sin 30) = 0.2; behind, as abeam;
// straight ahead, or farther than `within`, or a cap above v_max: v_max.
TEST(GoalApproach, SpeedByHand) {
  EXPECT_NEAR(approach_speed(0.2, M_PI / 2, 0.5, 1.0, 1.0), 0.1, 1e-12);
  EXPECT_NEAR(approach_speed(0.2, -M_PI / 2, 0.5, 1.0, 1.0), 0.1, 1e-12);
  EXPECT_NEAR(approach_speed(0.2, M_PI / 6, 0.5, 1.0, 1.0), 0.2, 1e-12);
  EXPECT_NEAR(approach_speed(0.2, M_PI, 0.5, 1.0, 1.0), 0.1, 1e-12);
  EXPECT_NEAR(approach_speed(0.2, M_PI / 2, 0.5, 1.0, 0.5), 0.05, 1e-12);  // half the turn rate
  EXPECT_EQ(approach_speed(0.2, 0.0, 0.5, 1.0, 1.0), 1.0);
  EXPECT_EQ(approach_speed(0.6, M_PI / 2, 0.5, 1.0, 1.0), 1.0);
  EXPECT_EQ(approach_speed(0.4, 0.1745, 0.5, 1.0, 1.0), 1.0);  // 0.2 / sin 10 deg = 1.15 > 1
  EXPECT_EQ(approach_speed(0.4, 0.1745, 0.5, 0.7, 1.0), 0.7);
}

// Against a brute-force simulation: a unicycle that turns toward its goal
// at up to w_max (w = clamp(bearing / h, +-w_max)) and drives at the capped
// speed, integrated in steps of h = 1 ms, reaches within 1 cm of the goal in
// at most 2 pi / w_max + 2 s from every start of two grids: bearings all
// round at distances up to 0.4 `within`, and bearings ahead of abeam at
// distances up to `within`. (From behind and farther, the circle of radius
// d / 2 can carry the robot out past `within`, where the cap ends: 0.25 m
// straight behind, with `within` 0.5 m, does.) Where the cap is below v_max
// and the goal is ahead of abeam, the goal lies on the tightest turning
// circle (radius v / w_max, centre abeam of the robot): the cap is the
// largest speed that does not leave the goal inside that circle. The same
// robot at v_max from 0.2 m abeam never comes within 0.1 m (the benchmark's
// goal tolerance): it circles round the goal.
TEST(GoalApproach, ReachesTheGoalAgainstSimulation) {
  const double wmax = 1.0, vmax = 1.0, within = 0.5, h = 1e-3;
  auto run = [&](double d, double b, bool capped, double tol) {
    double x = 0.0, y = 0.0, th = 0.0;
    const double gx = d * std::cos(b), gy = d * std::sin(b);
    for (int k = 0; k * h < 2.0 * M_PI / wmax + 2.0; ++k) {
      const double dist = std::hypot(gx - x, gy - y);
      if (dist < tol) return true;
      const double br = std::remainder(std::atan2(gy - y, gx - x) - th, 2.0 * M_PI);
      const double w = std::clamp(br / h, -wmax, wmax);
      const double v = capped ? approach_speed(dist, br, within, vmax, wmax) : vmax;
      x += v * std::cos(th) * h;
      y += v * std::sin(th) * h;
      th += w * h;
    }
    return false;
  };
  for (int i = 1; i <= 10; ++i)
    for (int j = -18; j <= 18; ++j) {
      const double d = 0.4 * within * i / 10.0, b = M_PI * j / 18.0;
      EXPECT_TRUE(run(d, b, true, 0.01)) << "d " << d << " b " << b;
    }
  for (int i = 1; i <= 24; ++i)
    for (int j = -17; j <= 17; ++j) {
      const double d = within * i / 25.0, b = M_PI / 2 * j / 18.0;
      EXPECT_TRUE(run(d, b, true, 0.01)) << "d " << d << " b " << b;
      const double v = approach_speed(d, b, within, vmax, wmax);
      if (v < vmax) {
        const double R = v / wmax, cy = b > 0 ? R : -R;  // the turning circle's centre (0, cy)
        EXPECT_NEAR(std::hypot(d * std::cos(b), d * std::sin(b) - cy), R, 1e-9) << "d " << d << " b " << b;
      }
    }
  EXPECT_FALSE(run(0.2, M_PI / 2, false, 0.1));
}

// `assist=none` is the network alone: the same episode, step for step, as
// each of the four additions switched off by its own parameter, whatever
// those parameters say; and the default differs from it (the additions act).
TEST(Assist, NoneIsTheNetworkAlone) {
  ASSERT_FALSE(default_weights("deepmnavigate").empty()) << "no shipped deepmnavigate model";
  Registries reg;
  register_policies(reg);
  const Scenario sc = generate_scenario("corridor", 8, 3);
  auto hashes = [&](const std::map<std::string, std::string>& params) {
    RunOptions opt;
    opt.policy = "deepmnavigate";
    opt.params = params;
    opt.seed = 5;
    Simulation sim(sc, reg, opt);
    std::vector<std::uint64_t> h{sim.scene().state_hash()};
    for (int k = 0; k < 150 && !sim.scene().done(); ++k) {
      sim.step();
      h.push_back(sim.scene().state_hash());
    }
    return h;
  };
  const auto off = hashes({{"guard", "0"}, {"recovery_after", "0"}, {"goal_approach", "0"}, {"guide", "none"}});
  EXPECT_EQ(hashes({{"assist", "none"}}), off);
  EXPECT_EQ(hashes({{"assist", "none"}, {"guard", "0.4"}, {"guide", "roadmap"}, {"goal_approach", "2"}}), off);
  EXPECT_NE(hashes({}), off);
  EXPECT_EQ(hashes({{"assist", "on"}}), hashes({}));
}
