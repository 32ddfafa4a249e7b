// Pinocchio 4.0.0 C++ timings of the work in model/benches/kinematics.rs, against the
// libpinocchio wheel in the peer venv. Built and run by tools/bench-kinematics.sh.
// Usage: bench_pinocchio MODEL.bin FRAME1 ... FRAME5, MODEL.bin written by Python
// (`pin.buildModelFromUrdf(urdf, pin.JointModelFreeFlyer()).saveToBinary(...)`, see
// bench_pinocchio.py) because the wheel ships no urdfdom headers.
// Prints one line per operation: "NAME MEDIAN_NS" (median over 9 repeats of timed loops).
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace pin = pinocchio;

static double median_ns(const std::function<void()> &f) {
  for (int i = 0; i < 20000; ++i) f();
  std::vector<double> runs;
  const int n = 20000;
  for (int r = 0; r < 9; ++r) {
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) f();
    auto t1 = std::chrono::steady_clock::now();
    runs.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / n);
  }
  std::sort(runs.begin(), runs.end());
  return runs[runs.size() / 2];
}

int main(int argc, char **argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s MODEL.bin F1 F2 F3 F4 F5\n", argv[0]);
    return 2;
  }
  pin::Model model;
  model.loadFromBinary(argv[1]);
  pin::Data data(model);
  std::vector<pin::FrameIndex> ee;
  for (int k = 2; k < 7; ++k) ee.push_back(model.getFrameId(argv[k]));
  Eigen::VectorXd lo = model.lowerPositionLimit, hi = model.upperPositionLimit;
  lo.head<3>().setConstant(-1.0);
  hi.head<3>().setConstant(1.0);
  std::srand(7);
  Eigen::VectorXd q = pin::randomConfiguration(model, lo, hi);
  Eigen::VectorXd v = Eigen::VectorXd::Random(model.nv);
  std::vector<pin::Data::Matrix6x> J(5, pin::Data::Matrix6x::Zero(6, model.nv));
  auto fk = [&] {
    pin::forwardKinematics(model, data, q);
    pin::updateFramePlacements(model, data);
  };
  auto jac = [&] {
    pin::computeJointJacobians(model, data, q);
    for (int k = 0; k < 5; ++k) {
      J[k].setZero();
      pin::getFrameJacobian(model, data, ee[k], pin::LOCAL_WORLD_ALIGNED, J[k]);
    }
  };
  auto ag = [&] { pin::ccrba(model, data, q, v); };
  std::printf("fk_all_frames %.1f\n", median_ns(fk));
  std::printf("jacobians_5 %.1f\n", median_ns(jac));
  std::printf("ag %.1f\n", median_ns(ag));
  std::printf("combined %.1f\n", median_ns([&] { fk(); jac(); ag(); }));
  return 0;
}
