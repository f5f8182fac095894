// End-link frame and derivative helpers for the derivative benchmarks
// (bench.cpp, casadi_gen.cpp, bench_casadi.cpp). Header-only.
//   * load_endframe(pm, pinmodel_path): reads robots/<robot>.endframe (written by
//     make_endframe.py) and adds the end-link BODY frame (e.g. wrist_3_link on
//     ur5, panda_link7 on panda_arm) to pm.model. Returns the frame id and the
//     Python-Pinocchio reference values at the .pinmodel reference state.
//   * endframe_check(): C++ (double) Pinocchio vs those Python values.
//   * the runtime reference computations used by the checks:
//       ref_rnea_derivatives  computeRNEADerivatives(q, v, a) -> dtau_dq, dtau_dv
//       ref_aba_derivatives   computeABADerivatives(q, v, tau) -> ddq_dq, ddq_dv,
//                             Minv (symmetrised from Pinocchio's upper triangle)
//       ref_frame_jacobian    computeFrameJacobian(q, fid, LOCAL_WORLD_ALIGNED) 6 x nv
//       ref_frame_bias_acc    forwardKinematics(q, v, 0) +
//                             getFrameClassicalAcceleration(fid, LOCAL_WORLD_ALIGNED)
//                             as [linear(3); angular(3)]
#pragma once

#include "pinmodel.hpp"

#include "pinocchio/algorithm/kinematics.hpp"
#include "pinocchio/algorithm/frames.hpp"
#include "pinocchio/algorithm/rnea-derivatives.hpp"
#include "pinocchio/algorithm/aba-derivatives.hpp"

struct EndFrame
{
  std::string frame_name, joint_name;
  pin::FrameIndex fid = 0; // 0: no .endframe file
  std::map<std::string, std::vector<double>> check;
  bool ok() const { return fid != 0; }
};

template<typename ModelT>
static pin::FrameIndex add_end_frame(ModelT & model, const std::string & frame_name,
                                     pin::JointIndex jid, const pin::SE3 & placement)
{
  typedef typename ModelT::Frame FrameT;
  typedef typename ModelT::SE3 SE3T;
  // append_inertia = false: the frame carries no inertia (the model's joint
  // inertias stay bit-identical to the .pinmodel import)
  return model.addFrame(
    FrameT(frame_name, jid, placement.template cast<typename ModelT::Scalar>(), pin::BODY),
    false);
}

static EndFrame load_endframe(PinModelFile & pm, const std::string & pinmodel_path)
{
  std::string path = pinmodel_path;
  const auto dot = path.rfind(".pinmodel");
  if (dot == std::string::npos)
    throw std::runtime_error("expected a .pinmodel path: " + path);
  path = path.substr(0, dot) + ".endframe";
  EndFrame ef;
  std::ifstream f(path);
  if (!f)
    return ef; // no end frame for this robot (fid == 0); see EndFrame::ok()
  pin::JointIndex jid = 0;
  pin::SE3 placement = pin::SE3::Identity();
  std::string line;
  while (std::getline(f, line))
  {
    std::istringstream is(line);
    std::string key;
    is >> key;
    if (key.empty() || key == "endframe" || key == "robot")
      continue;
    if (key == "end")
      break;
    if (key == "frame")
      is >> ef.frame_name >> ef.joint_name >> jid;
    else if (key == "placement")
    {
      auto x = read_nums(is);
      Eigen::Matrix3d R;
      R << x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8];
      placement = pin::SE3(R, Eigen::Vector3d(x[9], x[10], x[11]));
    }
    else if (key.rfind("check_", 0) == 0)
      ef.check[key.substr(6)] = read_nums(is);
    else
      throw std::runtime_error("unknown line in " + path + ": " + line);
  }
  if (jid == 0 || pm.model.names[jid] != ef.joint_name)
    throw std::runtime_error("end frame joint mismatch in " + path);
  ef.fid = add_end_frame(pm.model, ef.frame_name, jid, placement);
  return ef;
}

#ifndef ENDFRAME_NO_REF // casadi_gen.cpp does not need the double versions
// ---- runtime (double) reference computations --------------------------------
static void ref_rnea_derivatives(const pin::Model & model, pin::Data & data, const Vec & q,
                                 const Vec & v, const Vec & a, std::vector<Eigen::MatrixXd> & out)
{
  pin::computeRNEADerivatives(model, data, q, v, a);
  out = {data.dtau_dq, data.dtau_dv};
}

static void ref_aba_derivatives(const pin::Model & model, pin::Data & data, const Vec & q,
                                const Vec & v, const Vec & tau, std::vector<Eigen::MatrixXd> & out)
{
  pin::computeABADerivatives(model, data, q, v, tau);
  Eigen::MatrixXd Minv = data.Minv;
  Minv.triangularView<Eigen::StrictlyLower>() =
    Minv.transpose().triangularView<Eigen::StrictlyLower>();
  out = {data.ddq_dq, data.ddq_dv, Minv};
}

static Eigen::MatrixXd ref_frame_jacobian(const pin::Model & model, pin::Data & data, const Vec & q,
                                          pin::FrameIndex fid)
{
  pin::Data::Matrix6x J = pin::Data::Matrix6x::Zero(6, model.nv);
  pin::computeFrameJacobian(model, data, q, fid, pin::LOCAL_WORLD_ALIGNED, J);
  return J;
}

static Eigen::MatrixXd ref_frame_bias_acc(const pin::Model & model, pin::Data & data, const Vec & q,
                                          const Vec & v, pin::FrameIndex fid)
{
  pin::forwardKinematics(model, data, q, v, Vec::Zero(model.nv));
  const pin::Motion acc =
    pin::getFrameClassicalAcceleration(model, data, fid, pin::LOCAL_WORLD_ALIGNED);
  Eigen::MatrixXd out(6, 1);
  out << acc.linear(), acc.angular();
  return out;
}

// max |got - ref| / max(1, max |ref|)
static double rel_err(const Eigen::MatrixXd & got, const Eigen::MatrixXd & ref)
{
  return (got - ref).cwiseAbs().maxCoeff() / std::max(1.0, ref.cwiseAbs().maxCoeff());
}

// C++ runtime Pinocchio vs Python Pinocchio at the .pinmodel reference state
static double endframe_check(const PinModelFile & pm, const EndFrame & ef)
{
  const pin::Model & model = pm.model;
  pin::Data data(model);
  const int nv = model.nv;
  const Vec q = to_vec(pm.check.at("q")), v = to_vec(pm.check.at("v")),
            a = to_vec(pm.check.at("a")), tau = to_vec(pm.check.at("tau"));
  auto ref = [&](const std::string & key, int rows, int cols) -> Eigen::MatrixXd {
    const std::vector<double> & x = ef.check.at(key);
    if ((int)x.size() != rows * cols)
      throw std::runtime_error("bad size for check_" + key);
    return Eigen::Map<const Eigen::Matrix<double, -1, -1, Eigen::RowMajor>>(x.data(), rows, cols);
  };
  double err = 0;
  std::vector<Eigen::MatrixXd> out;
  ref_rnea_derivatives(model, data, q, v, a, out);
  err = std::max(err, rel_err(out[0], ref("dtau_dq", nv, nv)));
  err = std::max(err, rel_err(out[1], ref("dtau_dv", nv, nv)));
  ref_aba_derivatives(model, data, q, v, tau, out);
  err = std::max(err, rel_err(out[0], ref("ddq_dq", nv, nv)));
  err = std::max(err, rel_err(out[1], ref("ddq_dv", nv, nv)));
  err = std::max(err, rel_err(out[2], ref("Minv", nv, nv)));
  err = std::max(err, rel_err(ref_frame_jacobian(model, data, q, ef.fid), ref("J", 6, nv)));
  err = std::max(err, rel_err(ref_frame_bias_acc(model, data, q, v, ef.fid), ref("acc", 6, 1)));
  return err;
}
#endif // ENDFRAME_NO_REF
