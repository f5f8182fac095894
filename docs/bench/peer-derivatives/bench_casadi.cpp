// Timing harness for the CasADi-generated C code (see casadi_gen.cpp).
//
//   bench_casadi [--states N] [--batches B] [--min-batch-ms T] [--seed S] ROBOT.pinmodel...
//
// Built by build_casadi.sh: every generated <robot>_cg.c is compiled with
// gcc -O3 -march=native -DNDEBUG and linked in; cg_registry.h (written by
// build_casadi.sh) includes their headers and defines
// CG_ROBOTS = X(robot1) X(robot2) ... Same states, same timing method and same
// JSON line format as bench.cpp (peer "casadi-codegen"). Before timing, every
// generated function is checked against header-only Pinocchio (double) on 50
// random states.
//
// Derivative / frame functions (robots listed in CGD_ROBOTS, i.e. those with a
// robots/<robot>.endframe): rnea_derivatives, aba_derivatives, frame_jacobian,
// frame_bias_acceleration (see casadi_gen.cpp), checked the same way against
// Pinocchio's runtime computeRNEADerivatives, computeABADerivatives (Minv
// symmetrised), computeFrameJacobian(LOCAL_WORLD_ALIGNED) and
// forwardKinematics(q,v,0) + getFrameClassicalAcceleration(LOCAL_WORLD_ALIGNED)
// (endframe.hpp). The check line gives the max over all functions and states,
// the max at the first check state alone, and the max per algo.
//
//   bench_casadi [...] [--algos a,b,...] ROBOT.pinmodel...   (default: all functions)
#include "endframe.hpp"

#include "cg_registry.h"

#ifndef BENCH_FLAGS
#  define BENCH_FLAGS "?"
#endif

struct CgFun
{
  const char * name;
  int (*fn)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int);
  int (*work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);
  int kind; // 0 rnea(q,v,a) 1 crba(q) 2 aba(q,v,tau) 3 gravity(q) 4 nle(q,v) 5 coriolis(q,v)
            // 6 rnea_derivatives(q,v,a) 7 aba_derivatives(q,v,tau) 8 frame_jacobian(q)
            // 9 frame_bias_acceleration(q,v)
};

struct CgRobot
{
  const char * name;
  CgFun funs[6];
};

#define X(r)                                                                                   \
  {#r,                                                                                         \
   {{"rnea", r##_rnea, r##_rnea_work, 0},                                                      \
    {"crba_full", r##_crba, r##_crba_work, 1},                                                 \
    {"aba", r##_aba, r##_aba_work, 2},                                                         \
    {"gravity", r##_gravity, r##_gravity_work, 3},                                             \
    {"nle", r##_nle, r##_nle_work, 4},                                                         \
    {"coriolis", r##_coriolis, r##_coriolis_work, 5}}},
static const CgRobot g_robots[] = {CG_ROBOTS};
#undef X

struct CgdRobot
{
  const char * name;
  CgFun funs[4];
};
#ifndef CGD_ROBOTS
#  define CGD_ROBOTS
#endif
#define XD(r)                                                                                  \
  {#r,                                                                                         \
   {{"rnea_derivatives", r##_rnea_derivatives, r##_rnea_derivatives_work, 6},                  \
    {"aba_derivatives", r##_aba_derivatives, r##_aba_derivatives_work, 7},                     \
    {"frame_jacobian", r##_frame_jacobian, r##_frame_jacobian_work, 8},                        \
    {"frame_bias_acceleration", r##_frame_bias_acceleration,                                   \
     r##_frame_bias_acceleration_work, 9}}},
static const CgdRobot g_drobots[] = {CGD_ROBOTS{nullptr, {}}}; // sentinel last
#undef XD

static std::vector<std::string> g_algos; // empty: all

static int run_one(const std::string & file, int n_states, int batches, double min_batch_ms,
                   unsigned long seed);

int main(int argc, char ** argv)
{
  int n_states = 1000, batches = 15;
  double min_batch_ms = 20;
  unsigned long seed = 42;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i)
  {
    std::string s = argv[i];
    if (s == "--states")
      n_states = std::stoi(argv[++i]);
    else if (s == "--batches")
      batches = std::stoi(argv[++i]);
    else if (s == "--min-batch-ms")
      min_batch_ms = std::stod(argv[++i]);
    else if (s == "--seed")
      seed = std::stoul(argv[++i]);
    else if (s == "--algos")
    {
      std::stringstream ss(argv[++i]);
      std::string a;
      while (std::getline(ss, a, ','))
        g_algos.push_back(a);
    }
    else
      files.push_back(s);
  }
  int rc = 0;
  for (const auto & f : files)
    rc |= run_one(f, n_states, batches, min_batch_ms, seed);
  return rc;
}

static int run_one(const std::string & file, int n_states, int batches, double min_batch_ms,
                   unsigned long seed)
{
  PinModelFile pm = load_pinmodel(file);
  const EndFrame ef = load_endframe(pm, file); // adds the end-link frame (if any)
  const pin::Model & model = pm.model;
  const int nv = model.nv;
  pin::Data data(model);

  const CgRobot * rob = nullptr;
  for (const auto & r : g_robots)
    if (pm.name == r.name)
      rob = &r;
  if (!rob)
  {
    std::fprintf(stderr, "no generated code for robot %s (run build_casadi.sh %s)\n",
                 pm.name.c_str(), pm.name.c_str());
    return 1;
  }
  const CgdRobot * drob = nullptr;
  for (const auto & r : g_drobots)
    if (r.name && pm.name == r.name)
      drob = &r;
  if (drob && !ef.ok())
  {
    std::fprintf(stderr, "%s: derivative code generated but no .endframe file\n", pm.name.c_str());
    return 1;
  }
  std::vector<CgFun> funs(rob->funs, rob->funs + 6);
  if (drob)
    funs.insert(funs.end(), drob->funs, drob->funs + 4);
  if (!g_algos.empty())
  {
    std::vector<CgFun> sel;
    for (const auto & a : g_algos)
    {
      bool found = false;
      for (const auto & f : funs)
        if (a == f.name)
          sel.push_back(f), found = true;
      if (!found)
      {
        std::fprintf(stderr, "%s: no generated function %s\n", pm.name.c_str(), a.c_str());
        return 1;
      }
    }
    funs = sel;
  }

  // work buffers (max over functions)
  casadi_int mx_arg = 0, mx_res = 0, mx_iw = 0, mx_w = 0;
  for (const auto & f : funs)
  {
    casadi_int a, r, iw, w;
    f.work(&a, &r, &iw, &w);
    mx_arg = std::max(mx_arg, a), mx_res = std::max(mx_res, r);
    mx_iw = std::max(mx_iw, iw), mx_w = std::max(mx_w, w);
  }
  std::vector<const casadi_real *> arg(std::max<casadi_int>(mx_arg, 3));
  std::vector<casadi_real *> res(std::max<casadi_int>(mx_res, 3));
  std::vector<casadi_int> iw(mx_iw + 1);
  std::vector<casadi_real> w(mx_w + 1);
  // output buffers, column-major, large enough for every output (nv x nv or 6 x nv)
  std::vector<std::vector<casadi_real>> bufs(3, std::vector<casadi_real>(std::max(6, nv) * nv));

  auto call = [&](const CgFun & f, const State & s) {
    arg[0] = s.q.data();
    if (f.kind == 0 || f.kind == 6)
      arg[1] = s.v.data(), arg[2] = s.a.data();
    else if (f.kind == 2 || f.kind == 7)
      arg[1] = s.v.data(), arg[2] = s.tau.data();
    else if (f.kind == 4 || f.kind == 5 || f.kind == 9)
      arg[1] = s.v.data();
    res[0] = bufs[0].data(), res[1] = bufs[1].data(), res[2] = bufs[2].data();
    f.fn(arg.data(), res.data(), iw.data(), w.data(), 0);
  };

  // correctness vs header-only Pinocchio (double)
  double err = 0, err_first = 0;
  std::vector<double> err_algo(funs.size(), 0.0);
  const std::vector<State> chk = make_states(pm, 50, seed + 1);
  for (size_t is = 0; is < chk.size(); ++is)
  {
    const State & s = chk[is];
    for (size_t k = 0; k < funs.size(); ++k)
    {
      const CgFun & f = funs[k];
      call(f, s);
      std::vector<Eigen::MatrixXd> ref(1);
      switch (f.kind)
      {
      case 0: ref[0] = pin::rnea(model, data, CRef(s.q), CRef(s.v), CRef(s.a)); break;
      case 1:
        pin::crba(model, data, CRef(s.q));
        ref[0] = data.M;
        ref[0].triangularView<Eigen::StrictlyLower>() =
          ref[0].transpose().triangularView<Eigen::StrictlyLower>();
        break;
      case 2: ref[0] = pin::aba(model, data, CRef(s.q), CRef(s.v), CRef(s.tau)); break;
      case 3: ref[0] = pin::computeGeneralizedGravity(model, data, CRef(s.q)); break;
      case 4: ref[0] = pin::nonLinearEffects(model, data, CRef(s.q), CRef(s.v)); break;
      case 5: ref[0] = pin::computeCoriolisMatrix(model, data, CRef(s.q), CRef(s.v)); break;
      case 6: ref_rnea_derivatives(model, data, s.q, s.v, s.a, ref); break;
      case 7: ref_aba_derivatives(model, data, s.q, s.v, s.tau, ref); break;
      case 8: ref[0] = ref_frame_jacobian(model, data, s.q, ef.fid); break;
      case 9: ref[0] = ref_frame_bias_acc(model, data, s.q, s.v, ef.fid); break;
      }
      for (size_t o = 0; o < ref.size(); ++o)
      {
        const Eigen::Map<Eigen::MatrixXd> got(bufs[o].data(), ref[o].rows(), ref[o].cols());
        const double e = rel_err(got, ref[o]);
        err = std::max(err, e);
        err_algo[k] = std::max(err_algo[k], e);
        if (is == 0)
          err_first = std::max(err_first, e);
      }
    }
  }
  const bool ok = err < 1e-9;
  std::string by_algo;
  for (size_t k = 0; k < funs.size(); ++k)
  {
    char b[96];
    std::snprintf(b, sizeof b, "%s\"%s\":%.3e", k ? "," : "", funs[k].name, err_algo[k]);
    by_algo += b;
  }
  std::printf("{\"peer\":\"casadi-codegen\",\"casadi\":\"%s\",\"pinocchio\":\"%s\",\"robot\":\"%s\","
              "\"nq\":%d,\"nv\":%d,\"check\":\"%s\",\"max_rel_err_vs_pinocchio\":%.3e,"
              "\"check_states\":%d,\"max_rel_err_first_state\":%.3e,\"max_rel_err_by_algo\":{%s}%s%s%s}\n",
              CASADI_VERSION_STRING_, PINOCCHIO_VERSION, pm.name.c_str(), model.nq, nv,
              ok ? "ok" : "FAIL", err, (int)chk.size(), err_first, by_algo.c_str(),
              ef.ok() ? ",\"end_frame\":\"" : "", ef.ok() ? ef.frame_name.c_str() : "",
              ef.ok() ? "\"" : "");
  std::fflush(stdout);

  const std::vector<State> states = make_states(pm, n_states, seed);
  for (const auto & f : funs)
  {
    const Stats st = time_algo(
      states,
      [&](const State & s) {
        call(f, s);
        return bufs[0][0];
      },
      batches, min_batch_ms);
    std::printf(
      "{\"peer\":\"casadi-codegen\",\"pinocchio\":\"%s\",\"mode\":\"casadi-sx-codegen-c\","
      "\"robot\":\"%s\",\"nq\":%d,\"nv\":%d,\"algo\":\"%s\",\"ns_median\":%.2f,\"ns_min\":%.2f,"
      "\"ns_q1\":%.2f,\"ns_q3\":%.2f,\"batches\":%d,\"calls_per_batch\":%ld,"
      "\"states\":%d,\"flags\":\"%s\"}\n",
      PINOCCHIO_VERSION, pm.name.c_str(), model.nq, nv, f.name, st.median, st.min, st.q1, st.q3,
      batches, st.calls_per_batch, n_states, BENCH_FLAGS);
    std::fflush(stdout);
  }
  return ok ? 0 : 1;
}
