// CasADi code generation of Pinocchio algorithms (closest code-generation peer).
//
//   casadi_gen ROBOT.pinmodel OUTDIR [--no-cse]
//
// Loads the model (same .pinmodel as bench.cpp), casts it to
// pinocchio::ModelTpl<casadi::SX>, runs Pinocchio's templated algorithms on
// symbolic inputs (header-only, Scalar = casadi::SX) and lets CasADi's
// CodeGenerator emit plain C for them:
//   <robot>_rnea(q, v, a)   -> tau        pinocchio::rnea
//   <robot>_crba(q)         -> M (full, dense nv x nv; pinocchio::crba upper
//                              triangle, lower triangle filled by symbolic
//                              copies, i.e. no extra flops)
//   <robot>_aba(q, v, tau)  -> qdd        pinocchio::aba  (Convention::LOCAL)
//   <robot>_gravity(q)      -> g          pinocchio::computeGeneralizedGravity
//   <robot>_nle(q, v)       -> nle        pinocchio::nonLinearEffects
//   <robot>_coriolis(q, v)  -> C (dense)  pinocchio::computeCoriolisMatrix
// into OUTDIR/<robot>_cg.c and OUTDIR/<robot>_cg.h.
//
// Derivative / frame functions (only if robots/<robot>.endframe exists, written
// by make_endframe.py; it names the end-link frame, e.g. wrist_3_link for ur5,
// panda_link7 for panda_arm). Each goes to its own OUTDIR/<robot>_cgd_<algo>.c/.h
// so that its C compile time can be measured separately (build_casadi.sh):
//   <robot>_rnea_derivatives(q, v, a) -> dtau_dq, dtau_dv
//        casadi::SX::jacobian of the SX rnea expression (pinocchio::rnea on SX)
//        w.r.t. q and w.r.t. v
//   <robot>_aba_derivatives(q, v, tau) -> ddq_dq, ddq_dv, Minv
//        casadi::SX::jacobian of the SX aba expression (pinocchio::aba on SX,
//        Convention::LOCAL) w.r.t. q, v and tau (d ddq / d tau = M^-1, full)
//   <robot>_frame_jacobian(q) -> J (6 x nv)
//        pinocchio::computeFrameJacobian(q, end frame, LOCAL_WORLD_ALIGNED) on SX
//   <robot>_frame_bias_acceleration(q, v) -> [linear(3); angular(3)]
//        pinocchio::forwardKinematics(q, v, 0) + getFrameClassicalAcceleration(
//        end frame, LOCAL_WORLD_ALIGNED) on SX
// All dense outputs (column-major). Same "cse" option. One JSON stats line per
// function on stdout (n_instructions, n_nodes, sz_w, and for the derivative
// functions the symbolic build time in ms).
// SX functions are built with CasADi's common-subexpression elimination
// ("cse": true) unless --no-cse.
#include "pinocchio/autodiff/casadi.hpp"

#define ENDFRAME_NO_REF
#include "endframe.hpp"

#include <casadi/casadi.hpp>

typedef casadi::SX ADScalar;
typedef pin::ModelTpl<ADScalar> ADModel;
typedef ADModel::Data ADData;

static casadi::SX to_sx(const Eigen::Matrix<ADScalar, Eigen::Dynamic, Eigen::Dynamic> & m)
{
  casadi::SX out = casadi::SX::zeros(m.rows(), m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j)
      out(i, j) = m(i, j);
  // dense outputs: the harness reads plain column-major buffers
  return casadi::SX::densify(out);
}

int main(int argc, char ** argv)
{
  if (argc < 3)
  {
    std::cerr << "usage: casadi_gen ROBOT.pinmodel OUTDIR [--no-cse]\n";
    return 2;
  }
  const std::string path = argv[1], outdir = argv[2];
  const bool cse = !(argc > 3 && std::string(argv[3]) == "--no-cse");

  PinModelFile pm = load_pinmodel(path);
  const EndFrame ef = load_endframe(pm, path); // adds the end-link frame (if any)
  const pin::Model & model = pm.model;
  const int nq = model.nq, nv = model.nv;

  ADModel ad_model = model.cast<ADScalar>();
  ADData ad_data(ad_model);

  casadi::SX cs_q = casadi::SX::sym("q", nq), cs_v = casadi::SX::sym("v", nv),
             cs_a = casadi::SX::sym("a", nv), cs_tau = casadi::SX::sym("tau", nv);
  ADModel::ConfigVectorType q(nq);
  ADModel::TangentVectorType v(nv), a(nv), tau(nv);
  for (int i = 0; i < nq; ++i)
    q[i] = cs_q(i);
  for (int i = 0; i < nv; ++i)
  {
    v[i] = cs_v(i);
    a[i] = cs_a(i);
    tau[i] = cs_tau(i);
  }

  casadi::Dict fopts;
  fopts["cse"] = cse;

  std::vector<casadi::Function> fs;

  pin::rnea(ad_model, ad_data, q, v, a);
  fs.emplace_back(pm.name + "_rnea", casadi::SXVector{cs_q, cs_v, cs_a},
                  casadi::SXVector{to_sx(ad_data.tau)}, fopts);

  pin::crba(ad_model, ad_data, q);
  Eigen::Matrix<ADScalar, Eigen::Dynamic, Eigen::Dynamic> M = ad_data.M;
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j < i; ++j)
      M(i, j) = M(j, i);
  fs.emplace_back(pm.name + "_crba", casadi::SXVector{cs_q}, casadi::SXVector{to_sx(M)}, fopts);

  pin::aba(ad_model, ad_data, q, v, tau);
  fs.emplace_back(pm.name + "_aba", casadi::SXVector{cs_q, cs_v, cs_tau},
                  casadi::SXVector{to_sx(ad_data.ddq)}, fopts);

  pin::computeGeneralizedGravity(ad_model, ad_data, q);
  fs.emplace_back(pm.name + "_gravity", casadi::SXVector{cs_q}, casadi::SXVector{to_sx(ad_data.g)},
                  fopts);

  pin::nonLinearEffects(ad_model, ad_data, q, v);
  fs.emplace_back(pm.name + "_nle", casadi::SXVector{cs_q, cs_v}, casadi::SXVector{to_sx(ad_data.nle)},
                  fopts);

  pin::computeCoriolisMatrix(ad_model, ad_data, q, v);
  fs.emplace_back(pm.name + "_coriolis", casadi::SXVector{cs_q, cs_v},
                  casadi::SXVector{to_sx(ad_data.C)}, fopts);

  casadi::Dict gopts;
  gopts["with_header"] = true;
  gopts["casadi_real"] = "double";
  gopts["casadi_int"] = "long long int";
  const std::string base = pm.name + "_cg";
  casadi::CodeGenerator gen(base + ".c", gopts);
  for (auto & f : fs)
  {
    gen.add(f);
    std::printf("{\"robot\":\"%s\",\"function\":\"%s\",\"cse\":%s,\"n_instructions\":%lld,"
                "\"n_nodes\":%lld,\"sz_w\":%lld}\n",
                pm.name.c_str(), f.name().c_str(), cse ? "true" : "false",
                (long long)f.n_instructions(), (long long)f.n_nodes(), (long long)f.sz_w());
  }
  gen.generate(outdir + "/");
  std::fprintf(stderr, "wrote %s/%s.c\n", outdir.c_str(), base.c_str());

  if (!ef.ok())
  {
    std::fprintf(stderr, "no %s.endframe: derivative functions not generated\n", pm.name.c_str());
    return 0;
  }
  using clk = std::chrono::steady_clock;
  auto ms_since = [](clk::time_point t0) {
    return std::chrono::duration<double, std::milli>(clk::now() - t0).count();
  };
  auto emit = [&](const std::string & algo, const casadi::Function & f, double build_ms) {
    const std::string b = pm.name + "_cgd_" + algo;
    casadi::CodeGenerator g(b + ".c", gopts);
    g.add(f);
    const auto t0 = clk::now();
    g.generate(outdir + "/");
    std::printf("{\"robot\":\"%s\",\"function\":\"%s\",\"file\":\"%s.c\",\"cse\":%s,"
                "\"n_instructions\":%lld,\"n_nodes\":%lld,\"sz_w\":%lld,\"symbolic_ms\":%.1f,"
                "\"codegen_ms\":%.1f,\"end_frame\":\"%s\"}\n",
                pm.name.c_str(), f.name().c_str(), b.c_str(), cse ? "true" : "false",
                (long long)f.n_instructions(), (long long)f.n_nodes(), (long long)f.sz_w(),
                build_ms, ms_since(t0), ef.frame_name.c_str());
    std::fflush(stdout);
  };
  // ad_model was cast after load_endframe: it contains the end frame
  {
    const auto t0 = clk::now();
    pin::rnea(ad_model, ad_data, q, v, a);
    const casadi::SX tau_sx = to_sx(ad_data.tau);
    casadi::Function f(pm.name + "_rnea_derivatives", casadi::SXVector{cs_q, cs_v, cs_a},
                       casadi::SXVector{casadi::SX::densify(casadi::SX::jacobian(tau_sx, cs_q)),
                                        casadi::SX::densify(casadi::SX::jacobian(tau_sx, cs_v))},
                       fopts);
    emit("rnea_derivatives", f, ms_since(t0));
  }
  {
    const auto t0 = clk::now();
    pin::aba(ad_model, ad_data, q, v, tau);
    const casadi::SX ddq_sx = to_sx(ad_data.ddq);
    casadi::Function f(pm.name + "_aba_derivatives", casadi::SXVector{cs_q, cs_v, cs_tau},
                       casadi::SXVector{casadi::SX::densify(casadi::SX::jacobian(ddq_sx, cs_q)),
                                        casadi::SX::densify(casadi::SX::jacobian(ddq_sx, cs_v)),
                                        casadi::SX::densify(casadi::SX::jacobian(ddq_sx, cs_tau))},
                       fopts);
    emit("aba_derivatives", f, ms_since(t0));
  }
  {
    const auto t0 = clk::now();
    ADData::Matrix6x J = ADData::Matrix6x::Zero(6, nv);
    pin::computeFrameJacobian(ad_model, ad_data, q, ef.fid, pin::LOCAL_WORLD_ALIGNED, J);
    casadi::Function f(pm.name + "_frame_jacobian", casadi::SXVector{cs_q},
                       casadi::SXVector{to_sx(J)}, fopts);
    emit("frame_jacobian", f, ms_since(t0));
  }
  {
    const auto t0 = clk::now();
    ADModel::TangentVectorType zero(nv);
    for (int i = 0; i < nv; ++i)
      zero[i] = ADScalar(0);
    pin::forwardKinematics(ad_model, ad_data, q, v, zero);
    const pin::MotionTpl<ADScalar> acc =
      pin::getFrameClassicalAcceleration(ad_model, ad_data, ef.fid, pin::LOCAL_WORLD_ALIGNED);
    Eigen::Matrix<ADScalar, Eigen::Dynamic, Eigen::Dynamic> accm(6, 1);
    accm << acc.linear(), acc.angular();
    casadi::Function f(pm.name + "_frame_bias_acceleration", casadi::SXVector{cs_q, cs_v},
                       casadi::SXVector{to_sx(accm)}, fopts);
    emit("frame_bias_acceleration", f, ms_since(t0));
  }
  return 0;
}
