// Analytic EKF Jacobians against central finite differences at many random states, plus
// hand-computed checks of the models themselves.
#include "hm/bridge/fusion/ekf_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

namespace hm::fusion {
namespace {

using Vec6 = StateVec<6>;
using Mat6 = StateMat<6>;
constexpr double kPi = 3.14159265358979323846;
constexpr double kStep = 1e-6;  // finite-difference step
constexpr double kTol = 1e-6;   // absolute tolerance on Jacobian entries

Vec6 random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-50.0, 50.0);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  std::uniform_real_distribution<double> rate(-2.0, 2.0);
  Vec6 s;
  s << pos(rng), pos(rng), ang(rng), rate(rng), rate(rng), 0.1 * rate(rng);
  return s;
}

// Difference of two measurement values; angle outputs are compared modulo 2 pi.
double diff(double a, double b, bool angle) {
  return angle ? wrap_angle_rad(a - b) : a - b;
}

// Central-difference Jacobian of a scalar function of the state.
template <class F>
RowVec<6> numeric_row(const Vec6& s, bool angle, F h) {
  RowVec<6> J;
  for (int i = 0; i < 6; ++i) {
    Vec6 sp = s, sm = s;
    sp(i) += kStep;
    sm(i) -= kStep;
    J(0, i) = diff(h(sp), h(sm), angle) / (2.0 * kStep);
  }
  return J;
}

TEST(EkfModel, WrapAngleHandTable) {
  struct Case {
    double in, out;
  };
  const Case cases[] = {{0.0, 0.0},
                        {kPi, -kPi},
                        {-kPi, -kPi},
                        {3.0 * kPi / 2.0, -kPi / 2.0},
                        {-3.0 * kPi / 2.0, kPi / 2.0},
                        {7.0, 7.0 - 2.0 * kPi},
                        {-20.0, -20.0 + 6.0 * kPi}};
  for (const Case& c : cases) EXPECT_NEAR(wrap_angle_rad(c.in), c.out, 1e-12) << c.in;
}

// wrap_rad skips fmod when a + pi is within one turn of zero: the result must be the full
// formula's to the bit, in that range, at its edges and far outside it.
TEST(EkfModel, WrapAngleFastPathIsTheFmodFormulaToTheBit) {
  const auto reference = [](double a) {
    double r = std::fmod(a + kPi, 2.0 * kPi);
    if (r < 0.0) r += 2.0 * kPi;
    return r - kPi;
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<double> inputs = {0.0,
                                -0.0,
                                kPi,
                                -kPi,
                                3.0 * kPi,
                                -3.0 * kPi,
                                1e-300,
                                -1e-300,
                                std::nextafter(kPi, 0.0),
                                std::nextafter(-3.0 * kPi, 0.0),
                                1e300,
                                -1e300};
  for (int i = 0; i < 200000; ++i) inputs.push_back(unit(rng) * std::pow(10.0, 4.0 * unit(rng)));
  for (double a : inputs) {
    const double got = wrap_angle_rad(a);
    const double want = reference(a);
    EXPECT_EQ(std::memcmp(&got, &want, sizeof got), 0) << a << " -> " << got << " vs " << want;
  }
  EXPECT_TRUE(std::isnan(wrap_angle_rad(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(wrap_angle_rad(std::numeric_limits<double>::quiet_NaN())));
}

TEST(EkfModel, MotionModelHandComputed) {
  Vec6 s = Vec6::Zero();
  s(kTheta) = kPi / 2.0;
  // A quarter circle of radius 1 m: ds = pi/2, dtheta = pi/2, midpoint heading 3 pi / 4.
  const OdomIncrement u{kPi / 2.0, kPi / 2.0, 2.0};
  const Vec6 out = motion_model<6>(s, u);
  EXPECT_NEAR(out(kX), kPi / 2.0 * std::cos(3.0 * kPi / 4.0), 1e-12);
  EXPECT_NEAR(out(kY), kPi / 2.0 * std::sin(3.0 * kPi / 4.0), 1e-12);
  EXPECT_NEAR(out(kTheta), -kPi, 1e-12);  // pi wraps to -pi
  EXPECT_NEAR(out(kV), kPi / 4.0, 1e-12);
  EXPECT_NEAR(out(kOmega), kPi / 4.0, 1e-12);
}

TEST(EkfModel, RelativeIncrementComposesThePoseExactly) {
  // pose (+) relative for relative poses that are no arc (lateral slip, sub-step curvature).
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> d(-0.3, 0.3), dth(-3.0, 3.0), ang(-kPi, kPi);
  for (int trial = 0; trial < 200; ++trial) {
    Vec6 s = Vec6::Zero();
    s(kX) = 10.0 * d(rng);
    s(kY) = 10.0 * d(rng);
    s(kTheta) = ang(rng);
    const double dx = d(rng), dy = d(rng), dt = dth(rng);
    const Vec6 out = motion_model<6>(s, relative_increment(dx, dy, dt, 0.1));
    const double c = std::cos(s(kTheta)), sn = std::sin(s(kTheta));
    ASSERT_NEAR(out(kX), s(kX) + c * dx - sn * dy, 1e-12);
    ASSERT_NEAR(out(kY), s(kY) + sn * dx + c * dy, 1e-12);
    ASSERT_NEAR(wrap_angle_rad(out(kTheta) - s(kTheta) - dt), 0.0, 1e-12);
  }
}

TEST(EkfJacobian, MotionModelMatchesFiniteDifferences) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> ds(-0.5, 0.5), dth(-0.6, 0.6), dt(0.005, 0.2);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec6 s = random_state(rng);
    // Every other trial with a lateral displacement (a relative pose, not an arc).
    const OdomIncrement u{ds(rng), dth(rng), dt(rng), trial % 2 == 0 ? 0.0 : 0.2 * ds(rng)};
    Mat6 F;
    InputMat<6> G;
    motion_jacobians<6>(s, u, F, G);
    for (int row = 0; row < 6; ++row) {
      const bool angle = (row == kTheta);
      const RowVec<6> Fn =
          numeric_row(s, angle, [&](const Vec6& x) { return motion_model<6>(x, u)(row); });
      for (int col = 0; col < 6; ++col)
        ASSERT_NEAR(F(row, col), Fn(0, col), kTol) << "F row " << row << " col " << col;
      // Input Jacobian: perturb ds and dtheta.
      for (int col = 0; col < 2; ++col) {
        OdomIncrement up = u, um = u;
        (col == 0 ? up.ds_m : up.dtheta_rad) += kStep;
        (col == 0 ? um.ds_m : um.dtheta_rad) -= kStep;
        const double g =
            diff(motion_model<6>(s, up)(row), motion_model<6>(s, um)(row), angle) / (2.0 * kStep);
        ASSERT_NEAR(G(row, col), g, kTol) << "G row " << row << " col " << col;
      }
    }
  }
}

TEST(EkfJacobian, ScalarMeasurementsMatchFiniteDifferences) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> lag(-0.3, 0.3), off(-0.4, 0.4);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec6 s = random_state(rng);
    const double l = lag(rng), ox = off(rng), oy = off(rng);
    RowVec<6> H, dummy;

    gyro_model<6>(s, H);
    RowVec<6> Hn = numeric_row(s, false, [&](const Vec6& x) { return gyro_model<6>(x, dummy); });
    ASSERT_LT((H - Hn).cwiseAbs().maxCoeff(), kTol) << "gyro";

    heading_model<6>(s, l, H);
    Hn = numeric_row(s, true, [&](const Vec6& x) { return heading_model<6>(x, l, dummy); });
    ASSERT_LT((H - Hn).cwiseAbs().maxCoeff(), kTol) << "heading";

    for (Axis axis : {Axis::X, Axis::Y}) {
      landmark_model<6>(s, axis, ox, oy, l, H);
      Hn = numeric_row(s, false,
                       [&](const Vec6& x) { return landmark_model<6>(x, axis, ox, oy, l, dummy); });
      ASSERT_LT((H - Hn).cwiseAbs().maxCoeff(), kTol) << "landmark axis " << int(axis);
    }
  }
}

TEST(EkfJacobian, PoseMeasurementMatchesFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lag(-0.3, 0.3);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec6 s = random_state(rng);
    const double l = lag(rng);
    PoseJac<6> H, dummy;
    pose_model<6>(s, l, H);
    for (int row = 0; row < 3; ++row) {
      const RowVec<6> Hn =
          numeric_row(s, row == 2, [&](const Vec6& x) { return pose_model<6>(x, l, dummy)(row); });
      ASSERT_LT((H.row(row) - Hn).cwiseAbs().maxCoeff(), kTol) << "pose row " << row;
    }
  }
}

TEST(EkfModel, LandmarkHandComputed) {
  // Robot at (1, 2) facing +y, sensor 0.1 m ahead and 0.05 m left, no lag:
  // sensor point = (1 - 0.05, 2 + 0.1).
  Vec6 s = Vec6::Zero();
  s << 1.0, 2.0, kPi / 2.0, 0.0, 0.0, 0.0;
  RowVec<6> H;
  EXPECT_NEAR(landmark_model<6>(s, Axis::X, 0.1, 0.05, 0.0, H), 0.95, 1e-12);
  EXPECT_NEAR(landmark_model<6>(s, Axis::Y, 0.1, 0.05, 0.0, H), 2.1, 1e-12);
  // Moving at 1 m/s along +y, a reading 0.2 s old saw the robot 0.2 m further back.
  s(kV) = 1.0;
  EXPECT_NEAR(landmark_model<6>(s, Axis::Y, 0.0, 0.0, 0.2, H), 1.8, 1e-12);
}

}  // namespace
}  // namespace hm::fusion
