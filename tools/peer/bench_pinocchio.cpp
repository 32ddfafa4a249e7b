// Pinocchio 4.0.0 C++ timings of the work in model/benches/kinematics.rs, against the
// libpinocchio wheel in the peer venv. Built and run by tools/bench-kinematics.sh.
// Usage: bench_pinocchio MODEL.txt FRAME1 ... FRAME5, MODEL.txt written by
// `bench_pinocchio.py URDF ... --export MODEL.txt` (the model Pinocchio's own URDF parser built:
// same joint types, lumped inertias and frames), because the wheel ships no urdfdom headers.
// Prints one line per operation: "NAME MEDIAN_NS" (median over 9 repeats of timed loops).
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/multibody.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>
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

static pin::SE3 read_se3(std::istringstream &in) {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in >> R(r, c);
  in >> t[0] >> t[1] >> t[2];
  return pin::SE3(R, t);
}

static pin::JointModel make_joint(const std::string &kind, const Eigen::Vector3d &axis) {
  if (kind == "JointModelRX") return pin::JointModelRX();
  if (kind == "JointModelRY") return pin::JointModelRY();
  if (kind == "JointModelRZ") return pin::JointModelRZ();
  if (kind == "JointModelRUBX") return pin::JointModelRUBX();
  if (kind == "JointModelRUBY") return pin::JointModelRUBY();
  if (kind == "JointModelRUBZ") return pin::JointModelRUBZ();
  if (kind == "JointModelPX") return pin::JointModelPX();
  if (kind == "JointModelPY") return pin::JointModelPY();
  if (kind == "JointModelPZ") return pin::JointModelPZ();
  if (kind == "JointModelRevoluteUnaligned") return pin::JointModelRevoluteUnaligned(axis);
  if (kind == "JointModelRevoluteUnboundedUnaligned") return pin::JointModelRevoluteUnboundedUnaligned(axis);
  if (kind == "JointModelPrismaticUnaligned") return pin::JointModelPrismaticUnaligned(axis);
  throw std::runtime_error("unsupported joint kind " + kind);
}

int main(int argc, char **argv) {
  if (argc != 7) {
    std::fprintf(stderr, "usage: %s MODEL.txt F1 F2 F3 F4 F5\n", argv[0]);
    return 2;
  }
  pin::Model model;
  model.addJoint(0, pin::JointModelFreeFlyer(), pin::SE3::Identity(), "root_joint");
  Eigen::VectorXd q, v;
  std::ifstream file(argv[1]);
  std::string line;
  while (std::getline(file, line)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    struct Check {
      std::istringstream &in;
      const std::string &line;
      ~Check() noexcept(false) {
        if (in.fail()) throw std::runtime_error("cannot parse model line: " + line);
      }
    } check{in, line};
    if (tag == "dims") {
      int nq, nv;
      in >> nq >> nv;
      q.resize(nq);
      v.resize(nv);
    } else if (tag == "q") {
      for (int i = 0; i < q.size(); ++i) in >> q[i];
    } else if (tag == "v") {
      for (int i = 0; i < v.size(); ++i) in >> v[i];
    } else if (tag == "joint") {
      std::string name, kind;
      std::size_t parent;
      Eigen::Vector3d axis;
      in >> name >> kind >> parent >> axis[0] >> axis[1] >> axis[2];
      pin::SE3 M = read_se3(in);
      model.addJoint(parent, make_joint(kind, axis), M, name);
    } else if (tag == "inertia") {
      std::size_t j;
      double m, xx, xy, yy, xz, yz, zz;
      Eigen::Vector3d c;
      in >> j >> m >> c[0] >> c[1] >> c[2] >> xx >> xy >> yy >> xz >> yz >> zz;
      model.appendBodyToJoint(j, pin::Inertia(m, c, pin::Symmetric3(xx, xy, yy, xz, yz, zz)));
    } else if (tag == "frame") {
      std::string name;
      std::size_t pj, pf;
      int type;
      in >> name >> pj >> pf >> type;
      pin::SE3 M = read_se3(in);
      model.addFrame(pin::Frame(name, pj, pf, M, static_cast<pin::FrameType>(type)), false);
    }
  }
  if (!file.eof() && file.fail()) {
    std::fprintf(stderr, "model file %s: read error\n", argv[1]);
    return 1;
  }
  if (q.size() != model.nq || v.size() != model.nv) {
    std::fprintf(stderr, "model file %s: dimensions do not match\n", argv[1]);
    return 1;
  }
  pin::Data data(model);
  std::vector<pin::FrameIndex> ee;
  for (int k = 2; k < 7; ++k) ee.push_back(model.getFrameId(argv[k]));
  std::vector<pin::Data::Matrix6x> J(5, pin::Data::Matrix6x::Zero(6, model.nv));
  // Eigen::Ref arguments select the wheel's compiled instantiations (what Python calls too).
  const Eigen::Ref<const Eigen::VectorXd> qr = q, vr = v;
  auto fk = [&] {
    pin::forwardKinematics(model, data, qr);
    pin::updateFramePlacements(model, data);
  };
  auto jac = [&] {
    pin::computeJointJacobians(model, data, qr);
    for (int k = 0; k < 5; ++k) {
      J[k].setZero();
      pin::getFrameJacobian(model, data, ee[k], pin::LOCAL_WORLD_ALIGNED, J[k]);
    }
  };
  auto ag = [&] { pin::ccrba(model, data, qr, vr); };
  std::printf("fk_all_frames %.1f\n", median_ns(fk));
  std::printf("jacobians_5 %.1f\n", median_ns(jac));
  std::printf("ag %.1f\n", median_ns(ag));
  std::printf("combined %.1f\n", median_ns([&] { fk(); jac(); ag(); }));
  // The same outputs with one fewer kinematics pass: computeJointJacobians runs FK itself.
  std::printf("combined_lean %.1f\n", median_ns([&] {
                pin::computeJointJacobians(model, data, qr);
                pin::updateFramePlacements(model, data);
                for (int k = 0; k < 5; ++k) {
                  J[k].setZero();
                  pin::getFrameJacobian(model, data, ee[k], pin::LOCAL_WORLD_ALIGNED, J[k]);
                }
                ag();
              }));
  // Sanity: the rebuilt model has the URDF's total mass.
  std::fprintf(stderr, "rebuilt model: nq %d nv %d frames %zu mass %.6f\n", model.nq, model.nv, model.frames.size(),
               pin::computeTotalMass(model));
  return 0;
}
