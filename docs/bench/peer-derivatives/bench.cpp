// Pinocchio peer benchmark (C++).
//
//   bench [--states N] [--batches B] [--min-batch-ms T] [--seed S]
//         [--algos a,b,...] ROBOT.pinmodel [...]
//
// ROBOT.pinmodel is written by make_robots.py from the URDF through
// pinocchio.buildModelFromUrdf (fixed base): a bit-exact text copy of the
// imported model (joint types/axes, parents, joint placements, body inertias,
// limits, armature) plus one reference state with the Python results, which is
// checked here before timing (line "check", max_rel_err_vs_python =
// max |cpp - python| / max(1, |python|) over all outputs).
//
// Why not parse the URDF here: Pinocchio's URDF parser is only shipped
// compiled (libpinocchio_parsers.so); calling it from a TU built with
// -march=native (AVX-512 => 64-byte Eigen alignment) while the library was
// built for generic x86-64 exchanges Eigen-containing objects across an ABI
// boundary whose layout can differ. The text model keeps this TU fully
// header-only.
//
// Build modes (see build.sh):
//   default       : header-only. PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION is
//                   NOT defined, so every algorithm template is instantiated
//                   in this TU and compiled with this TU's flags
//                   (-O3 -march=native -DNDEBUG). No libpinocchio* is linked.
//   BENCH_LINKED  : PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION defined, the
//                   algorithms come precompiled from the wheel's
//                   libpinocchio_default.so (built by the wheel makers for
//                   generic x86-64); this TU is built WITHOUT -march=native
//                   to stay ABI compatible with that library.
//
// Timing: for each robot, N (default 1000) random states (q within the URDF
// limits, v ~ U(-2,2), a ~ U(-5,5), tau ~ U(-10,10)) are precomputed. A batch
// runs the algorithm over all N states, repeated R times, where R is chosen so
// that a batch lasts >= --min-batch-ms (default 20 ms). B batches (default 15)
// are timed with std::chrono::steady_clock; the reported figure is the median
// over batches of (batch time / calls in batch), in ns per call; min, q1, q3
// are given too. One JSON object per (robot, algorithm) on stdout.
//
// Algorithms (all with the default Pinocchio calls unless noted):
//   crba        pinocchio::crba(model, data, q)  [Convention::LOCAL, default]
//               NOTE: fills ONLY the upper triangle of data.M (no
//               symmetrisation is timed).
//   crba_world  pinocchio::crba(model, data, q, Convention::WORLD)  (upper tri.)
//   rnea        pinocchio::rnea(model, data, q, v, a)
//   coriolis    pinocchio::computeCoriolisMatrix(model, data, q, v)
//   gravity     pinocchio::computeGeneralizedGravity(model, data, q)
//   nle         pinocchio::nonLinearEffects(model, data, q, v)
//   aba         pinocchio::aba(model, data, q, v, tau)  [Convention::LOCAL, default]
//   aba_world   pinocchio::aba(model, data, q, v, tau, Convention::WORLD)
// Derivative / frame algorithms (added for the derivative benchmarks; need
// robots/<robot>.endframe from make_endframe.py for the end-link frame):
//   rnea_derivatives  pinocchio::computeRNEADerivatives(model, data, q, v, a)
//                     -> data.dtau_dq, data.dtau_dv (and data.M = dtau/da,
//                     upper triangle, which Pinocchio fills as a by-product)
//   aba_derivatives   pinocchio::computeABADerivatives(model, data, q, v, tau)
//                     -> data.ddq_dq, data.ddq_dv, data.Minv (upper triangle)
//   frame_jacobian    pinocchio::computeFrameJacobian(model, data, q, fid,
//                     LOCAL_WORLD_ALIGNED, J), fid = end-link frame; J (6 x nv)
//                     is zeroed once before timing (all columns are written
//                     each call: every joint supports the end link)
//   frame_bias_acceleration
//                     pinocchio::forwardKinematics(model, data, q, v, 0) +
//                     pinocchio::getFrameClassicalAcceleration(model, data, fid,
//                     LOCAL_WORLD_ALIGNED)  (= Jdot v + centrifugal term of the
//                     classical acceleration, i.e. the frame's bias acceleration)
// The "check" line also carries max_rel_err_deriv_vs_python: these four
// against Python Pinocchio at the reference state stored in the .endframe file.
// Each call's output is consumed (one element is added to a volatile sink)
// so the calls cannot be optimised away.

#include "endframe.hpp"

#ifndef BENCH_MODE
#  ifdef BENCH_LINKED
#    define BENCH_MODE "linked-libpinocchio_default"
#  else
#    define BENCH_MODE "header-only"
#  endif
#endif
#ifndef BENCH_FLAGS
#  define BENCH_FLAGS "?"
#endif

int main(int argc, char ** argv)
{
  int n_states = 1000, batches = 15;
  double min_batch_ms = 20;
  unsigned long seed = 42;
  std::string algos_arg = "crba,crba_world,rnea,coriolis,gravity,nle,aba,aba_world";
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    std::string s = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc)
        throw std::runtime_error("missing value for " + s);
      return argv[++i];
    };
    if (s == "--states")
      n_states = std::stoi(next());
    else if (s == "--batches")
      batches = std::stoi(next());
    else if (s == "--min-batch-ms")
      min_batch_ms = std::stod(next());
    else if (s == "--seed")
      seed = std::stoul(next());
    else if (s == "--algos")
      algos_arg = next();
    else if (s == "-h" || s == "--help")
    {
      std::cerr << "usage: bench [--states N] [--batches B] [--min-batch-ms T] [--seed S] "
                   "[--algos crba,crba_world,rnea,coriolis,gravity,nle,aba,aba_world,"
                   "rnea_derivatives,aba_derivatives,frame_jacobian,frame_bias_acceleration] "
                   "ROBOT.pinmodel...\n";
      return 0;
    }
    else
      files.push_back(s);
  }
  std::vector<std::string> algos;
  {
    std::stringstream ss(algos_arg);
    std::string a;
    while (std::getline(ss, a, ','))
      algos.push_back(a);
  }

  int rc = 0;
  for (const auto & path : files)
  {
    PinModelFile pm = load_pinmodel(path);
    const EndFrame ef = load_endframe(pm, path); // adds the end-link frame (if any)
    const pin::Model & model = pm.model;
    pin::Data data(model);
    const double err = self_check(pm);
    const double err_d = ef.ok() ? endframe_check(pm, ef) : 0.0;
    const bool ok = err < 1e-9 && err_d < 1e-9;
    if (!ok)
      rc = 1;
    if (ef.ok())
      std::printf(
        "{\"peer\":\"pinocchio-cpp\",\"pinocchio\":\"%s\",\"mode\":\"%s\",\"robot\":\"%s\","
        "\"nq\":%d,\"nv\":%d,\"check\":\"%s\",\"max_rel_err_vs_python\":%.3e,"
        "\"max_rel_err_deriv_vs_python\":%.3e,\"end_frame\":\"%s\",\"end_frame_joint\":\"%s\"}\n",
        PINOCCHIO_VERSION, BENCH_MODE, pm.name.c_str(), model.nq, model.nv, ok ? "ok" : "FAIL",
        err, err_d, ef.frame_name.c_str(), ef.joint_name.c_str());
    else
      std::printf(
        "{\"peer\":\"pinocchio-cpp\",\"pinocchio\":\"%s\",\"mode\":\"%s\",\"robot\":\"%s\","
        "\"nq\":%d,\"nv\":%d,\"check\":\"%s\",\"max_rel_err_vs_python\":%.3e}\n",
        PINOCCHIO_VERSION, BENCH_MODE, pm.name.c_str(), model.nq, model.nv, ok ? "ok" : "FAIL",
        err);
    std::fflush(stdout);
    const std::vector<State> states = make_states(pm, n_states, seed);
    const Vec zero_nv = Vec::Zero(model.nv);
    pin::Data::Matrix6x J = pin::Data::Matrix6x::Zero(6, model.nv);

    for (const auto & algo : algos)
    {
      Stats st;
      if (algo == "crba")
        st = time_algo(
          states,
          [&](const State & s) {
            pin::crba(model, data, CRef(s.q));
            return data.M(0, model.nv - 1);
          },
          batches, min_batch_ms);
      else if (algo == "crba_world")
        st = time_algo(
          states,
          [&](const State & s) {
            pin::crba(model, data, CRef(s.q), pin::Convention::WORLD);
            return data.M(0, model.nv - 1);
          },
          batches, min_batch_ms);
      else if (algo == "rnea")
        st = time_algo(
          states,
          [&](const State & s) { return pin::rnea(model, data, CRef(s.q), CRef(s.v), CRef(s.a))[0]; },
          batches, min_batch_ms);
      else if (algo == "coriolis")
        st = time_algo(
          states,
          [&](const State & s) {
            return pin::computeCoriolisMatrix(model, data, CRef(s.q), CRef(s.v))(0, model.nv - 1);
          },
          batches, min_batch_ms);
      else if (algo == "gravity")
        st = time_algo(
          states,
          [&](const State & s) { return pin::computeGeneralizedGravity(model, data, CRef(s.q))[0]; },
          batches, min_batch_ms);
      else if (algo == "nle")
        st = time_algo(
          states,
          [&](const State & s) { return pin::nonLinearEffects(model, data, CRef(s.q), CRef(s.v))[0]; },
          batches, min_batch_ms);
      else if (algo == "aba")
        st = time_algo(
          states,
          [&](const State & s) { return pin::aba(model, data, CRef(s.q), CRef(s.v), CRef(s.tau))[0]; },
          batches, min_batch_ms);
      else if (algo == "aba_world")
        st = time_algo(
          states,
          [&](const State & s) {
            return pin::aba(
              model, data, CRef(s.q), CRef(s.v), CRef(s.tau), pin::Convention::WORLD)[0];
          },
          batches, min_batch_ms);
      else if (algo == "rnea_derivatives")
        st = time_algo(
          states,
          [&](const State & s) {
            pin::computeRNEADerivatives(model, data, CRef(s.q), CRef(s.v), CRef(s.a));
            return data.dtau_dq(model.nv - 1, 0) + data.dtau_dv(0, model.nv - 1);
          },
          batches, min_batch_ms);
      else if (algo == "aba_derivatives")
        st = time_algo(
          states,
          [&](const State & s) {
            pin::computeABADerivatives(model, data, CRef(s.q), CRef(s.v), CRef(s.tau));
            return data.ddq_dq(model.nv - 1, 0) + data.ddq_dv(0, model.nv - 1)
                   + data.Minv(0, model.nv - 1);
          },
          batches, min_batch_ms);
      else if ((algo == "frame_jacobian" || algo == "frame_bias_acceleration") && !ef.ok())
      {
        std::cerr << algo << ": no end frame for " << pm.name << " (run make_endframe.py "
                  << pm.name << ")\n";
        return 2;
      }
      else if (algo == "frame_jacobian")
        st = time_algo(
          states,
          [&](const State & s) {
            pin::computeFrameJacobian(model, data, CRef(s.q), ef.fid, pin::LOCAL_WORLD_ALIGNED, J);
            return J(0, 0) + J(5, model.nv - 1);
          },
          batches, min_batch_ms);
      else if (algo == "frame_bias_acceleration")
        st = time_algo(
          states,
          [&](const State & s) {
            pin::forwardKinematics(model, data, CRef(s.q), CRef(s.v), CRef(zero_nv));
            return pin::getFrameClassicalAcceleration(
                     model, data, ef.fid, pin::LOCAL_WORLD_ALIGNED)
              .linear()[0];
          },
          batches, min_batch_ms);
      else
      {
        std::cerr << "unknown algo " << algo << "\n";
        return 2;
      }
      std::printf(
        "{\"peer\":\"pinocchio-cpp\",\"pinocchio\":\"%s\",\"mode\":\"%s\",\"robot\":\"%s\","
        "\"nq\":%d,\"nv\":%d,\"algo\":\"%s\",\"ns_median\":%.2f,\"ns_min\":%.2f,"
        "\"ns_q1\":%.2f,\"ns_q3\":%.2f,\"batches\":%d,\"calls_per_batch\":%ld,"
        "\"states\":%d,\"flags\":\"%s\"}\n",
        PINOCCHIO_VERSION, BENCH_MODE, pm.name.c_str(), model.nq, model.nv, algo.c_str(),
        st.median, st.min, st.q1, st.q3, batches, st.calls_per_batch, n_states, BENCH_FLAGS);
      std::fflush(stdout);
    }
  }
  return rc;
}
