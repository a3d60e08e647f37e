#include "solver/simulation/simulation.hpp"

#include "solver/base/geometry.hpp"
#include "solver/neighbours/neighbour_grid.hpp"
#include "solver/remap/remapping.hpp"
#include "solver/sph/diffusion.hpp"
#include "solver/sph/signal_speed.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <stdexcept>
#include <utility>

namespace sphsw {

namespace {
// The largest |u| and sqrt(g h) + |u| over particles i < n, with
// speed_and_depth(i) = {|u_i|, h_i}: list_skin()'s inputs.
template <class F> std::pair<double, double> fastest_speeds(std::size_t n, double gravity, F&& speed_and_depth) {
  double fastest = 0, fastest_signal = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto [speed, depth] = speed_and_depth(i);
    fastest = std::max(fastest, speed);
    fastest_signal = std::max(fastest_signal, std::sqrt(gravity * std::max(depth, 0.0)) + speed);
  }
  return {fastest, fastest_signal};
}
} // namespace

Simulation::Simulation(const Case& c, SimulationSettings s)
    : case_(c), settings_(s), terms_(c.terms()), omega_(c.rotation_vector()),
      radius_(earth::radius), gravity_(earth::gravity),
      exchange_(std::make_unique<ParticleExchange>(s.communicator)) {
  if (terms_.forcing && s.scheme.depth != DepthEquation::continuity)
    throw std::invalid_argument("case " + c.id() + " is forced: its depth source needs --depth continuity "
                                "(a summation depth has no place for it)");
  if (terms_.momentum && s.scheme.depth == DepthEquation::continuity &&
      s.scheme.gradient != PressureGradient::least_squares)
    throw std::invalid_argument("--depth continuity needs --gradient least-squares (for its divergence)");
  if (s.scheme.diffusion > 0) {
    // The depth's diffusion is a tendency added along the path, which a
    // depth summed from the masses has no place for; the Laplacian comes
    // from the least-squares fits.
    if (!terms_.momentum)
      throw std::invalid_argument("case " + c.id() + " is advection only: --diffusion acts on the momentum and "
                                  "depth equations, which it does not solve");
    if (s.scheme.depth != DepthEquation::continuity || s.scheme.gradient != PressureGradient::least_squares)
      throw std::invalid_argument("--diffusion needs --depth continuity and --gradient least-squares (the depth's "
                                  "diffusion is a tendency of the carried depth; a summation depth has no place "
                                  "for it)");
  }
  const double spacing = radius_ * std::sqrt(4 * std::numbers::pi / static_cast<double>(s.particles));
  spacing_ = spacing;
  H_ = s.scheme.eta * spacing;
  kernel_ = std::make_unique<SphericalKernel>(s.scheme.kernel, 2 * H_, radius_);
}

InitialisationReport Simulation::initialise() {
  InitialisationReport report;
  double clock = MPI_Wtime();
  auto lap = [&](double& into) {
    const double now = MPI_Wtime();
    into += now - clock;
    clock = now;
  };
  const auto points = initial_points(settings_.particles, settings_.point_set, settings_.jitter, settings_.jitter_seed);
  report.point_quality = point_set_quality(points, settings_.communicator);
  const std::size_t n = points.size();
  global_particles_ = n;
  report.smoothing_length = H_;
  report.support = kernel_->support();
  // The whole set's positions on every rank (cheap: a formula per point), so
  // that the ids do not depend on the rank count; everything else is
  // computed by each rank for its own particles and their ghosts.
  p_.resize(n);
  p_.owned = n;
  for (std::size_t i = 0; i < n; ++i) {
    p_.id[i] = static_cast<std::int64_t>(i);
    p_.set_position(i, radius_ * points[i]);
  }
  order_by_cell(points);
  // The initial state's speeds at every particle (the velocities are set
  // after distribute(), which needs the skin).
  const auto [fastest, fastest_signal] = fastest_speeds(terms_.momentum ? n : 0, gravity_, [&](std::size_t i) {
    const Vec3 X = p_.position(i);
    return std::pair{case_.velocity(X).norm(), case_.depth(X)};
  });
  skin_ = list_skin(fastest, fastest_signal);
  lap(report.seconds.points);
  if (!terms_.momentum) {
    // Advection only: the tracer is carried, not summed; no masses to fit.
    // (Replicated still: no pair sums follow, only this neighbour count.)
    list_.build(p_, kernel_->support(), skin_, radius_);
    volume_.assign(n, 4 * std::numbers::pi * radius_ * radius_ / static_cast<double>(n));
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 X = p_.position(i);
      p_.h[i] = case_.depth(X);
      p_.m[i] = volume_[i] * p_.h[i];
      p_.set_velocity(i, tangent_part(case_.prescribed_velocity(time_, X), X / radius_));
    }
    std::vector<double> unused;
    summation_depth(p_, list_, *kernel_, radius_, geometry_, unused); // for the neighbour count only
    std::size_t inside = 0;
    for (double q : geometry_.w) inside += q > 0;
    report.mean_neighbours = static_cast<double>(inside) / static_cast<double>(n);
    distribute({{&volume_, 1}});
    return report;
  }
  distribute({});
  // Owned and ghost particles alike: a ghost's values are its owner's, from
  // the same functions at the same position.
  for (std::size_t i = 0; i < p_.size(); ++i) {
    const Vec3 X = p_.position(i);
    p_.set_velocity(i, tangent_part(case_.velocity(X), points[static_cast<std::size_t>(p_.id[i])]));
    p_.h[i] = case_.depth(X);
  }
  lap(report.seconds.distribute);
  const bool continuity = settings_.scheme.depth == DepthEquation::continuity;
  const GhostRefresh refresh = [&](std::vector<double>& x) { exchange_->update_ghosts({{&x, 1}}); };
  // The particles sit at the reference set now: its volumes are fitted on
  // them, with their lists.
  if (continuity || settings_.scheme.remap_every > 0)
    reference_ = make_reference_set(points, p_, list_, *kernel_, radius_, settings_.communicator, refresh);
  if (continuity) {
    // The depth is carried, so it starts exact; m_i = V_i h_i.
    for (std::size_t i = 0; i < p_.size(); ++i)
      p_.m[i] = reference_.volume[static_cast<std::size_t>(p_.id[i])] * p_.h[i];
    report.mass_fit = reference_.volume_fit;
  } else {
    report.mass_fit = fit_masses(p_, list_, *kernel_, radius_, p_.h, settings_.communicator, refresh);
  }
  lap(report.seconds.fit);
  evaluate_initial_forces(true);
  lap(report.seconds.forces);
  unsigned long long pairs = this->pairs().pairs();
  MPI_Allreduce(MPI_IN_PLACE, &pairs, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, settings_.communicator);
  report.mean_neighbours = static_cast<double>(pairs) / static_cast<double>(n);
  return report;
}

InitialisationReport Simulation::initialise(const ParticleSnapshot& state) {
  const std::size_t n = state.size();
  if (n != settings_.particles)
    throw std::invalid_argument("restart: the snapshot has " + std::to_string(n) + " particles, the settings " +
                                std::to_string(settings_.particles));
  InitialisationReport report;
  report.smoothing_length = H_;
  report.support = kernel_->support();
  global_particles_ = n;
  time_ = state.time;
  steps_ = state.steps;
  last_cfl_ = state.last_cfl;
  p_.resize(n);
  p_.owned = n;
  p_.id = state.id;
  p_.x = state.x; p_.y = state.y; p_.z = state.z;
  p_.u = state.u; p_.v = state.v; p_.w = state.w;
  p_.m = state.m; p_.h = state.h;
  std::vector<Vec3> points(n);
  for (std::size_t i = 0; i < n; ++i) points[i] = p_.position(i) / radius_;
  report.point_quality = point_set_quality(points);
  const auto [fastest, fastest_signal] =
      fastest_speeds(n, gravity_, [&](std::size_t i) { return std::pair{p_.velocity(i).norm(), p_.h[i]}; });
  skin_ = list_skin(fastest, fastest_signal); // the results do not depend on it: a restart may differ
  if (!terms_.momentum) {
    if (state.volume.size() != n) throw std::invalid_argument("restart: the snapshot has no particle volumes");
    volume_ = state.volume;
    distribute({{&volume_, 1}});
    return report;
  }
  auto need = [&](const std::vector<double>& a, std::size_t width, const char* what) {
    if (a.size() != width * n) throw std::invalid_argument(std::string("restart: the snapshot lacks ") + what);
  };
  need(state.ax, 1, "the accelerations");
  need(state.ay, 1, "the accelerations");
  need(state.az, 1, "the accelerations");
  need(state.zeta, 1, "the vorticity");
  ax_ = state.ax;
  ay_ = state.ay;
  az_ = state.az;
  forces_.zeta = state.zeta;
  const bool viscous = settings_.scheme.viscosity_alpha > 0 || settings_.scheme.viscosity_beta > 0;
  std::vector<ParticleField> fields = {{&ax_, 1}, {&ay_, 1}, {&az_, 1}, {&forces_.zeta, 1}};
  if (viscous && settings_.scheme.viscosity_switch == ViscositySwitch::balsara) {
    need(state.balsara, 1, "the Balsara factors of the viscosity switch");
    switch_ = state.balsara;
    fields.push_back({&switch_, 1});
  }
  if (viscous && settings_.scheme.viscosity_switch == ViscositySwitch::reconstruction) {
    need(state.velocity_gradient, 9, "the velocity gradients of the viscosity switch");
    velocity_gradient_ = state.velocity_gradient;
    fields.push_back({&velocity_gradient_, 9});
  }
  lagged_ready_ = true;
  distribute(fields);
  if (settings_.scheme.depth == DepthEquation::continuity || settings_.scheme.remap_every > 0)
    reference_ = make_reference_set(initial_points(n, settings_.point_set, settings_.jitter, settings_.jitter_seed),
                                    *kernel_, radius_, skin_, *decomposition_,
                                    settings_.communicator);
  std::vector<double> depth; // the pair geometry (and count) only: h is the snapshot's
  use_reference_pairs_ = false;
  summation_depth(p_, list_, *kernel_, radius_, geometry_, depth);
  if (settings_.scheme.gradient == PressureGradient::least_squares) {
    // The next step's first depth update uses them (and its diffusion the
    // Laplacian's).
    least_squares_gradient_weights(p_, radius_, H_, 3, geometry_, settings_.scheme.diffusion > 0);
    gradient_fallbacks_ += geometry_.fit_fallbacks;
  }
  unsigned long long pairs = geometry_.pairs();
  MPI_Allreduce(MPI_IN_PLACE, &pairs, 1, MPI_UNSIGNED_LONG_LONG, MPI_SUM, settings_.communicator);
  report.mean_neighbours = static_cast<double>(pairs) / static_cast<double>(n);
  return report;
}

double Simulation::list_skin(double fastest, double fastest_signal) const {
  const double largest = settings_.scheme.skin;
  // Without remaps lists are searched whenever one runs out, however long
  // it lasts; 0.3 ran 10 % faster than 0.15 at N = 40962 (W6, the summation
  // scheme: rebuilds every 4 steps instead of 2). Advection builds a list
  // once, to count neighbours.
  const double usual = std::min(largest, 0.3);
  if (!terms_.momentum || settings_.scheme.remap_every <= 0 || !(fastest_signal > 0)) return usual;
  // A step moves a particle at most |u| dt = cfl H |u| / max(sqrt(g h) + |u|)
  // (stable_time_step()), and a list allows skin * R / 2 = skin * H of
  // motion, so remap_every steps need skin >= remap_every cfl |u|_max /
  // max(sqrt(g h) + |u|). Margin 2: flows speed up (W5 at N = 2562 needed
  // 1.8 times its initial figure, W2, W3, GAL and W6 1.0-1.2; with 1.5 W5's
  // lists ran out in 244 of 267 cycles at N = 10242). A wider list costs the
  // passes nothing (they read the near list), only its searches and the
  // near list's rebuilds: LSB and W4 within 1 % at N = 40962.
  const double needed = 2.0 * settings_.scheme.remap_every * settings_.cfl * fastest / fastest_signal;
  return std::clamp(needed, usual, largest);
}

double Simulation::search_angle() const { return kernel_->support() * (1 + skin_) / radius_; }

namespace {
// The near list's skin. Its pass tests (1 + 0.3)^2 = 1.7 listed pairs per
// pair in the support instead of 4 at list_'s skin of 1.0, and it lasts
// about 4-9 steps (what list_ lasted at this skin before the skin per run).
constexpr double near_skin = 0.3;
// The narrowest near list worth building late in list_'s life: a build costs
// about 0.85 of a pass over list_, and a skin of 0.15 lasts two or three
// steps at a W6 run's motion (0.05 H a step), each pass then testing 1.3
// listed pairs per pair in the support instead of list_'s 4.
constexpr double shortest_near_skin = 0.15;
} // namespace

double Simulation::near_skin_after(double moved) const {
  return std::min(near_skin, NeighbourList::near_skin_within(kernel_->support(), skin_, radius_, moved));
}

void Simulation::refresh_near_list() {
  // Called just after list_'s build: a near list of near_skin if list_'s
  // skin leaves room for one (none for runs without remaps, whose lists
  // have a skin of 0.3 themselves).
  const double support = kernel_->support();
  use_near_ = NeighbourList::near_skin_within(support, skin_, radius_, 0.0) > near_skin;
  if (!use_near_) return;
  // At list_'s remembered configuration (the reference set: the first list
  // and every remap's), near_ is the one built there before.
  const std::uint64_t configuration = list_.remembered_configuration();
  if (configuration != 0 && configuration == reference_near_configuration_) {
    near_ = reference_near_;
    return;
  }
  near_.build_within(list_, p_, support, near_skin, radius_);
  if (configuration != 0) {
    reference_near_ = near_;
    reference_near_configuration_ = configuration;
  }
}

std::vector<ParticleField> Simulation::lagged_fields() {
  std::vector<ParticleField> fields;
  if (!lagged_ready_) return fields;
  const bool viscous = settings_.scheme.viscosity_alpha > 0 || settings_.scheme.viscosity_beta > 0;
  if (viscous && settings_.scheme.viscosity_switch == ViscositySwitch::balsara) fields.push_back({&switch_, 1});
  if (viscous && settings_.scheme.viscosity_switch == ViscositySwitch::reconstruction)
    fields.push_back({&velocity_gradient_, 9});
  return fields;
}

void Simulation::distribute(const std::vector<ParticleField>& replicated_fields) {
  decomposition_ = std::make_unique<DomainDecomposition>(search_angle(), exchange_->ranks());
  std::vector<std::int64_t> count(decomposition_->cells().cell_count(), 0);
  for (std::size_t i = 0; i < p_.size(); ++i) ++count[decomposition_->cells().cell_of(p_.position(i) / radius_)];
  decomposition_->balance(count);
  exchange_->select_owned(p_, replicated_fields, *decomposition_, radius_);
  // Advection only: no pair forces, so no ghosts and no migration.
  if (!terms_.momentum) return;
  // Nothing moves here; migrate() orders the owned particles by the curve.
  exchange_->migrate(p_, replicated_fields, *decomposition_, radius_);
  exchange_->build_ghosts(p_, replicated_fields, *decomposition_, search_angle(), radius_);
  // Remembered: every remap distributes the same reference set again.
  list_.build(p_, kernel_->support(), skin_, radius_, true);
  refresh_near_list();
}

void Simulation::redistribute() {
  ++rebuilds_;
  if (settings_.rebalance_every > 0 && rebuilds_ % settings_.rebalance_every == 0 && exchange_->ranks() > 1) {
    // Global particle counts per cell: integers, so the sum is exact and
    // every rank computes the same new decomposition.
    std::vector<long long> count(decomposition_->cells().cell_count(), 0);
    for (std::size_t i = 0; i < p_.owned; ++i) ++count[decomposition_->cells().cell_of(p_.position(i) / radius_)];
    MPI_Allreduce(MPI_IN_PLACE, count.data(), static_cast<int>(count.size()), MPI_LONG_LONG, MPI_SUM,
                  settings_.communicator);
    decomposition_->balance(std::vector<std::int64_t>(count.begin(), count.end()));
  }
  std::vector<ParticleField> carried = lagged_fields();
  exchange_->migrate(p_, carried, *decomposition_, radius_);
  exchange_->build_ghosts(p_, carried, *decomposition_, search_angle(), radius_);
  list_.build(p_, kernel_->support(), skin_, radius_);
  refresh_near_list();
}

ParticleSnapshot Simulation::snapshot(int root) const {
  auto fields = particle_fields(p_);
  const std::size_t base = fields.size();
  auto* self = const_cast<Simulation*>(this); // gather() only reads the arrays
  std::vector<double> zeta = forces_.zeta;
  if (terms_.momentum) {
    zeta.resize(p_.size());
    fields.push_back({&zeta, 1});
    fields.push_back({&self->ax_, 1});
    fields.push_back({&self->ay_, 1});
    fields.push_back({&self->az_, 1});
  } else {
    fields.push_back({&self->volume_, 1});
  }
  const std::size_t lagged_base = fields.size();
  for (const auto& f : self->lagged_fields()) fields.push_back(f);
  std::vector<std::vector<double>> g;
  ParticleSnapshot s;
  exchange_->gather(p_, fields, root, s.id, g);
  s.time = time_;
  s.steps = steps_;
  s.last_cfl = last_cfl_;
  if (exchange_->rank() != root) return s;
  std::vector<double>* out[] = {&s.x, &s.y, &s.z, &s.u, &s.v, &s.w, &s.m, &s.h};
  for (std::size_t k = 0; k < base; ++k) *out[k] = std::move(g[k]);
  if (terms_.momentum) {
    s.zeta = std::move(g[base]);
    s.ax = std::move(g[base + 1]);
    s.ay = std::move(g[base + 2]);
    s.az = std::move(g[base + 3]);
  } else {
    s.volume = std::move(g[base]);
  }
  for (std::size_t k = lagged_base; k < fields.size(); ++k)
    (fields[k].width == 9 ? s.velocity_gradient : s.balsara) = std::move(g[k]);
  return s;
}

double Simulation::stable_time_step() const {
  // Advection only: no gravity waves, the wind alone sets the step (and at
  // most cfl days, should the wind vanish).
  double fastest = fastest_signal_speed(p_, terms_.momentum ? gravity_ : 0.0);
  if (!terms_.momentum) fastest = std::max(fastest, H_ / earth::day);
  MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, settings_.communicator);
  const double advective = settings_.cfl * H_ / fastest;
  if (!(settings_.scheme.diffusion > 0)) return advective;
  return std::min(advective, diffusive_time_step());
}

double Simulation::diffusive_time_step() const {
  // The diffusion is explicit: the velocity's is a forward-Euler step of
  // dt (the kicks around x^n both take the force of u^(n-1/2)), the depth's
  // two of dt / 2. Forward Euler on du/dt = nu L u is stable for the real
  // eigenvalues of L in [-2 / (nu dt), 0], and by Gershgorin every
  // eigenvalue of L lies within max_i 2 sum_j |L_ij| of 0 (the diagonal is
  // -sum_j L_ij). So dt <= 1 / (nu max_i sum_j |L_ij|) is stable; half of
  // it leaves room for the eigenvalues' imaginary parts (L is not
  // symmetric). On a quasi-uniform set max_i sum_j |L_ij| is C / H^2 with
  // C = 4.0, 5.3 with 30 % jitter (tests/solver/test_least_squares_operators.cpp),
  // so this is dt <= H^2 / (10 nu): 2.8e4 s at N = 40962 and nu = 1e5,
  // far above the CFL step there (about 170 s): the gravity waves set the
  // step of GAL perturbed.
  const PairGeometry& g = pairs();
  double largest = 0;
  for (std::size_t i = 0; i < p_.owned; ++i) {
    double sum = 0;
    for (std::size_t k = g.start[i]; k < g.start[i + 1]; ++k) sum += std::abs(g.lap[k]);
    largest = std::max(largest, sum);
  }
  // A maximum: exact, so the same on every rank count.
  MPI_Allreduce(MPI_IN_PLACE, &largest, 1, MPI_DOUBLE, MPI_MAX, settings_.communicator);
  return 0.5 / (settings_.scheme.diffusion * largest);
}

void Simulation::order_by_cell(const std::vector<Vec3>& points) {
  const std::size_t n = points.size();
  const NeighbourGrid grid(points, kernel_->support() / radius_);
  std::vector<std::size_t> cell(n), order(n);
  for (std::size_t i = 0; i < n; ++i) cell[i] = grid.cell_of(points[i]);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cell[a] < cell[b]; });
  p_.permute(order);
}

bool Simulation::update_pairs(bool want_vorticity, std::vector<double>* divergence) {
  const SchemeOptions& scheme = settings_.scheme;
  const bool continuity = scheme.depth == DepthEquation::continuity;
  const bool least_squares = scheme.gradient == PressureGradient::least_squares;
  const bool viscous = scheme.viscosity_alpha > 0 || scheme.viscosity_beta > 0;
  const bool contact = scheme.contact_radius * spacing_ > 0 && scheme.contact_strength > 0;
  // The Laplacian weights from the same fits, for a run with diffusion only.
  const bool diffusing = scheme.diffusion > 0;
  // The default scheme's passes read W_ij and g_ij alone (the fit, the
  // divergence and the force); a diagnostic step's disorder measures also
  // read c_ij and q_ij, added after the sweep (complete_pair_geometry(),
  // summation_depth()'s values). The full depth pass and the fit apart made
  // a diagnostic step's pairs cost 1.55 sweeps, the sweep and the
  // completion 1.3 (perf shares, W6 N = 40962).
  const bool weights_only = continuity && least_squares && !viscous && !contact;
  const bool want_complete = !weights_only || want_vorticity;
  // With the continuity depth the pair geometry and g_ij depend on the
  // positions alone (the depth sum is not read): at a remembered
  // configuration (the reference set, which every remap restores: the same
  // particles at the same places in the same order, ghosts included) they
  // are those computed there before, to the bit. Kept complete once a step
  // wanted it so (a diagnostic step's remap); complete pairs serve a step
  // that wants W_ij alone with the same values.
  const std::uint64_t configuration = list_.remembered_configuration();
  const bool at_reference = continuity && configuration != 0 && list_.at_build_positions(p_);
  use_reference_pairs_ = at_reference;
  if (at_reference && reference_pairs_configuration_ == configuration &&
      (!want_complete || reference_pairs_.complete())) {
    gradient_fallbacks_ += reference_pairs_.fit_fallbacks; // counted as if fitted again
    return false;
  }
  PairGeometry& g = at_reference ? reference_pairs_ : geometry_;
  // Cubic: at N = 10242 it cut the initial W6 pressure-gradient error from
  // 1.0e-2 (corrected SPH) to 5.0e-5 (docs/measurements/accuracy.md).
  constexpr int gradient_degree = 3;
  if (weights_only) {
    // What pair_forces() then reads (its least-squares loop) and the fit
    // needs: the pairs and W_ij, no depth sum; the fit's g_ij in the same
    // sweep; c_ij and q_ij only for a diagnostic step.
    pair_and_gradient_weights(p_, pair_list(), *kernel_, radius_, H_, gradient_degree, g, divergence, diffusing);
    if (want_complete) complete_pair_geometry(p_, *kernel_, radius_, g);
  } else {
    summation_depth(p_, pair_list(), *kernel_, radius_, g, continuity ? summed_depth_ : p_.h);
    if (least_squares) least_squares_gradient_weights(p_, radius_, H_, gradient_degree, g, diffusing);
  }
  if (least_squares) gradient_fallbacks_ += g.fit_fallbacks;
  if (at_reference) reference_pairs_configuration_ = configuration;
  return weights_only && divergence;
}

void Simulation::carry_depth(double dt, double t, bool source_first, bool divergence_known) {
  if (!divergence_known) surface_divergence(p_, pairs(), divergence_);
  const bool diffusing = settings_.scheme.diffusion > 0;
  if (!terms_.forcing && !diffusing) {
    for (std::size_t i = 0; i < p_.owned; ++i) p_.h[i] *= std::exp(-divergence_[i] * dt);
    return;
  }
  if (diffusing) depth_diffusion();
  // Dh/Dt = -h div_s u + S + nu lap_s (h + hs). The source and the
  // diffusion change the column's fluid, not its area V_i = m_i / h_i (only
  // the divergence does): m_i follows h_i by their factor, so V_i is that
  // of the update without them. The diffusion, like the source, is taken
  // after the first half's decay and before the second's, each time of the
  // depth at the half's start (h^n at x^n, h^(n+1/2) at x^(n+1)): first
  // order in time in the diffusion alone, whose time error is dt / 4 times
  // its own rate of change, far below its size (docs/design/method.md).
  const SourcesAtParticles* sources = terms_.forcing ? &sources_at(t) : nullptr;
  for (std::size_t i = 0; i < p_.owned; ++i) {
    double rate = sources ? sources->s[i] : 0.0;
    if (diffusing) rate += depth_diffusion_[i];
    const double source = dt * rate;
    double h = p_.h[i];
    if (!source_first) h *= std::exp(-divergence_[i] * dt);
    const double forced = h + source;
    p_.m[i] *= forced / h;
    h = forced;
    if (source_first) h *= std::exp(-divergence_[i] * dt);
    p_.h[i] = h;
  }
}

void Simulation::depth_diffusion() {
  // The ghosts' depths of this moment (after a half step they hold those
  // of its start unless a rebuild copied the owners' since; one rank has
  // the owners' always): refreshed, so the sum is the same at any rank count.
  exchange_->update_ghosts({{&p_.h, 1}});
  // The free surface: the spectral model diffuses g (h + hs), not h.
  surface_.assign(p_.h.begin(), p_.h.end());
  if (terms_.topography)
    for (std::size_t i = 0; i < p_.size(); ++i) surface_[i] += case_.topography(p_.position(i));
  surface_laplacian(p_, pairs(), surface_, depth_diffusion_);
  for (double& x : depth_diffusion_) x *= settings_.scheme.diffusion;
}

void Simulation::evaluate_initial_forces(bool want_vorticity) {
  update_pairs(want_vorticity);
  evaluate_forces(want_vorticity, time_);
  lagged_ready_ = true;
  const auto lagged = lagged_fields();
  if (lagged.empty()) return; // a second evaluation would repeat the first
  exchange_->update_ghosts(lagged);
  evaluate_forces(want_vorticity, time_); // again, now with the switch's input of this state
}

// The remap in four steps: twice the flow at its own particles, gather the
// whole flow on every rank, find the reference particles this rank owns
// (once), and reconstruct them from the flow (remapping.hpp).
void Simulation::remap(bool want_vorticity) {
  // Every particle of the flow on every rank, in id order (each new value
  // reads the flow within its MLS support; with twicing that flow is twiced
  // first, each rank at its own particles, over their pairs in id order):
  // the new state then does not depend on the decomposition.
  const bool twicing = settings_.scheme.remap_interpolation == RemapInterpolation::twicing;
  std::vector<std::vector<double>> twiced;
  std::size_t twicing_fallbacks = 0;
  const auto fields = twicing ? twiced_flow_fields(twiced, twicing_fallbacks) : particle_fields(p_);
  Particles flow = gathered_flow(fields);
  const std::size_t n = global_particles_;
  std::vector<double> flow_bottom;
  if (terms_.topography && !twicing)
    for (std::size_t j = 0; j < n; ++j) flow_bottom.push_back(case_.topography(flow.position(j)));
  RemapOutcome outcome;
  RemapMethod method;
  method.degree = settings_.scheme.remap_degree;
  method.twicing = false; // done above
  method.summation = settings_.scheme.depth == DepthEquation::summation;
  auto bottom_at = [&](const std::vector<std::size_t>& ids_wanted) {
    std::vector<double> b;
    if (terms_.topography)
      for (std::size_t k : ids_wanted) b.push_back(case_.topography(radius_ * reference_.points[k]));
    return b;
  };
  ++remaps_;
  lagged_ready_ = false;
  if (method.summation) {
    // The mass refit of the summation depth solves over the whole new set:
    // every rank remaps all of it, then keeps its own.
    std::vector<std::size_t> all(n);
    std::iota(all.begin(), all.end(), std::size_t{0});
    p_ = remap_to_reference_set(flow, reference_, all, MPI_COMM_SELF, *kernel_, radius_, H_, skin_,
                                method, flow_bottom, bottom_at(all), outcome);
    order_by_cell(reference_.points);
    distribute({});
  } else {
    if (!reference_decomposition_) own_reference_particles();
    // Each rank makes exactly the particles it owns, already in migrate()'s
    // order: nothing to migrate.
    p_ = remap_to_reference_set(flow, reference_, reference_owned_, settings_.communicator, *kernel_, radius_, H_,
                                skin_, method, flow_bottom, bottom_at(reference_owned_), outcome);
    decomposition_ = std::make_unique<DomainDecomposition>(*reference_decomposition_);
    exchange_->build_ghosts(p_, {}, *decomposition_, search_angle(), radius_);
    list_.build(p_, kernel_->support(), skin_, radius_, true);
    refresh_near_list();
  }
  outcome.fallbacks += twicing_fallbacks;
  remap_mass_correction_ = std::max(remap_mass_correction_, std::abs(1.0 - outcome.mass_scale));
  evaluate_initial_forces(want_vorticity);
}

std::vector<ParticleField> Simulation::twiced_flow_fields(std::vector<std::vector<double>>& twiced,
                                                          std::size_t& fallbacks) {
  // Twicing at the particles from this step's pairs (within the support
  // already: no search), each rank its own; the flow then carries the
  // twiced free surface h + hs in place of h, and the twiced velocity.
  exchange_->update_ghosts({{&p_.u, 1}, {&p_.v, 1}, {&p_.w, 1}}); // the second half kick's
  std::vector<double> surface(p_.h);
  if (terms_.topography)
    for (std::size_t j = 0; j < p_.size(); ++j) surface[j] += bottom_[j];
  fallbacks = twice_at_particles(p_, pairs(), kernel_->value(0.0), radius_, H_, settings_.scheme.remap_degree,
                                 {&p_.u, &p_.v, &p_.w, &surface}, twiced);
  // particle_fields()' order, which gathered_flow() reads back.
  return {{&p_.x, 1}, {&p_.y, 1}, {&p_.z, 1}, {&twiced[0], 1}, {&twiced[1], 1}, {&twiced[2], 1}, {&p_.m, 1},
          {&twiced[3], 1}};
}

Particles Simulation::gathered_flow(const std::vector<ParticleField>& fields) {
  std::vector<std::int64_t> ids;
  std::vector<std::vector<double>> g;
  exchange_->gather(p_, fields, 0, ids, g);
  const std::size_t n = global_particles_;
  ids.resize(n);
  g.resize(fields.size());
  MPI_Bcast(ids.data(), static_cast<int>(n), MPI_INT64_T, 0, settings_.communicator);
  for (auto& a : g) {
    a.resize(n);
    MPI_Bcast(a.data(), static_cast<int>(n), MPI_DOUBLE, 0, settings_.communicator);
  }
  Particles flow;
  flow.resize(n);
  flow.owned = n;
  flow.id = ids;
  std::vector<double>* into[] = {&flow.x, &flow.y, &flow.z, &flow.u, &flow.v, &flow.w, &flow.m, &flow.h};
  for (std::size_t k = 0; k < fields.size(); ++k) *into[k] = std::move(g[k]);
  return flow;
}

void Simulation::own_reference_particles() {
  // Each rank reconstructs the reference particles it will own. After a
  // remap the particles are the reference set, so the decomposition is
  // always the one its cell counts give (what distribute() computes):
  // kept from the first remap.
  const std::size_t n = global_particles_;
  reference_decomposition_ = std::make_unique<DomainDecomposition>(search_angle(), exchange_->ranks());
  std::vector<std::int64_t> count(reference_decomposition_->cells().cell_count(), 0);
  // The unit vectors as distribute() computes them, X / a, to the bit.
  auto unit = [&](std::size_t k) -> Vec3 { return (radius_ * reference_.points[k]) / radius_; };
  for (std::size_t k = 0; k < n; ++k) ++count[reference_decomposition_->cells().cell_of(unit(k))];
  reference_decomposition_->balance(count);
  std::vector<std::size_t> curve;
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t cell = reference_decomposition_->cells().cell_of(unit(k));
    if (reference_decomposition_->owner_of_cell(cell) != exchange_->rank()) continue;
    reference_owned_.push_back(k);
    curve.push_back(reference_decomposition_->curve_position(cell));
  }
  // migrate()'s order (the ids are k): computed once instead of that
  // sort at every remap (4.5 ms at N = 40962).
  const std::vector<std::size_t> order = storage_order(curve, reference_owned_);
  std::vector<std::size_t> sorted(order.size());
  for (std::size_t t = 0; t < order.size(); ++t) sorted[t] = reference_owned_[order[t]];
  reference_owned_ = std::move(sorted);
}

void Simulation::evaluate_forces(bool want_vorticity, double t) {
  if (terms_.topography) {
    bottom_.resize(p_.size());
    for (std::size_t i = 0; i < p_.size(); ++i) bottom_[i] = case_.topography(p_.position(i));
  }
  if (terms_.forcing || settings_.scheme.diffusion > 0) {
    // A depth source or the diffusion changes m_i too (carry_depth): the
    // ghosts' V_j = m_j / h_j (disorder measures, SPH sums) need both.
    exchange_->update_ghosts({{&p_.h, 1}, {&p_.m, 1}});
  } else {
    exchange_->update_ghosts({{&p_.h, 1}});
  }
  ForceSettings fs;
  fs.gradient = settings_.scheme.gradient;
  fs.gravity = gravity_;
  fs.viscosity_alpha = settings_.scheme.viscosity_alpha;
  fs.viscosity_beta = settings_.scheme.viscosity_beta;
  fs.smoothing_length = H_;
  fs.want_vorticity = want_vorticity;
  fs.viscosity_switch = settings_.scheme.viscosity_switch;
  fs.balsara = &switch_;
  fs.velocity_gradient = &velocity_gradient_;
  fs.bottom = terms_.topography ? &bottom_ : nullptr;
  fs.contact_radius = settings_.scheme.contact_radius * spacing_;
  fs.contact_strength = settings_.scheme.contact_strength;
  pair_forces(p_, pairs(), fs, radius_, forces_);
  // Lagged inputs of the viscosity switch for the next evaluation; the
  // ghosts' entries are refreshed before it.
  switch_ = forces_.balsara;
  velocity_gradient_ = forces_.velocity_gradient;
  switch_.resize(switch_.empty() ? 0 : p_.size());
  velocity_gradient_.resize(velocity_gradient_.empty() ? 0 : 9 * p_.size());
  ax_ = forces_.ax;
  ay_ = forces_.ay;
  az_ = forces_.az;
  // nu P lap_s u of the current velocities (the ghosts' are current: every
  // caller refreshed them with the positions), part of the acceleration the
  // kicks around x^(n+1) apply and a restart reads back.
  if (settings_.scheme.diffusion > 0)
    add_velocity_diffusion(p_, pairs(), settings_.scheme.diffusion, radius_, ax_, ay_, az_);
  if (terms_.forcing) {
    // The momentum source at the positions and time of this evaluation: the
    // kicks around a step then take it at (x^n, t^n) and (x^(n+1), t^(n+1)),
    // the velocity-Verlet form of a time-dependent force (second order).
    const SourcesAtParticles& sources = sources_at(t);
    for (std::size_t i = 0; i < p_.owned; ++i) {
      ax_[i] += sources.fx[i];
      ay_[i] += sources.fy[i];
      az_[i] += sources.fz[i];
    }
  }
}

const Simulation::SourcesAtParticles& Simulation::sources_at(double t) {
  SourcesAtParticles& c = sources_;
  const std::size_t n = p_.owned;
  auto same = [n](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == n && std::equal(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(n), a.begin());
  };
  if (c.t == t && same(c.x, p_.x) && same(c.y, p_.y) && same(c.z, p_.z)) return c;
  c.t = t;
  c.x.assign(p_.x.begin(), p_.x.begin() + static_cast<std::ptrdiff_t>(n));
  c.y.assign(p_.y.begin(), p_.y.begin() + static_cast<std::ptrdiff_t>(n));
  c.z.assign(p_.z.begin(), p_.z.begin() + static_cast<std::ptrdiff_t>(n));
  for (auto* a : {&c.fx, &c.fy, &c.fz, &c.s}) a->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Case::Forcing f = case_.forcing(t, p_.position(i));
    c.fx[i] = f.momentum.x();
    c.fy[i] = f.momentum.y();
    c.fz[i] = f.momentum.z();
    c.s[i] = f.depth;
  }
  return c;
}

void Simulation::kick(double dt) {
  kick_velocities(p_, ax_, ay_, az_, {omega_.x(), omega_.y(), omega_.z()}, terms_.coriolis, dt, radius_);
}

void Simulation::drift(double dt) { drift_on_great_circles(p_, dt, radius_); }

void Simulation::advect(double dt) {
  const double t = time_;
  auto wind = [&](double s, const Vec3& X) { return case_.prescribed_velocity(s, X); };
  auto on_sphere = [&](const Vec3& X) -> Vec3 { return radius_ * X.normalized(); };
  double fastest = 0;
  for (std::size_t i = 0; i < p_.owned; ++i) {
    const Vec3 X = p_.position(i);
    const Vec3 k1 = wind(t, X);
    const Vec3 k2 = wind(t + 0.5 * dt, on_sphere(X + 0.5 * dt * k1));
    const Vec3 k3 = wind(t + 0.5 * dt, on_sphere(X + 0.5 * dt * k2));
    const Vec3 k4 = wind(t + dt, on_sphere(X + dt * k3));
    const Vec3 Xn = on_sphere(X + (dt / 6) * (k1 + 2 * k2 + 2 * k3 + k4));
    const Vec3 U = tangent_part(wind(t + dt, Xn), Xn / radius_);
    p_.set_position(i, Xn);
    p_.set_velocity(i, U);
    fastest = std::max(fastest, U.norm());
  }
  MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, settings_.communicator);
  last_cfl_ = dt * fastest / H_;
}

void Simulation::step(double dt, bool want_vorticity) {
  if (!(dt > 0) || !std::isfinite(dt)) throw std::runtime_error("non-positive or non-finite time step");
  if (!terms_.momentum) {
    // The tracer h_i and the mass m_i are carried unchanged.
    advect(dt);
    time_ += dt;
    ++steps_;
    return;
  }
  const bool continuity = settings_.scheme.depth == DepthEquation::continuity;
  const double t_next = time_ + dt;
  kick(0.5 * dt);
  if (continuity) {
    // Depth over the first half step with u^(n+1/2) at the pairs of x^n, the
    // second half below at those of x^(n+1): symmetric in time, so second
    // order (a one-sided update was first order, measured). A depth source
    // enters the same way: taken at (x^n, t^n) after the first half's decay
    // and at (x^(n+1), t^(n+1)) before the second's, the second half being
    // the first's adjoint, so that h^(n+1) = (h^n e^(-D^n dt/2) + (dt/2)
    // (S^n + S^(n+1))) e^(-D^(n+1) dt/2): second order like the unforced
    // update (docs/design/method.md, "Forcing").
    exchange_->update_ghosts({{&p_.u, 1}, {&p_.v, 1}, {&p_.w, 1}});
    carry_depth(0.5 * dt, time_, false);
  }
  drift(dt);
  // One rank's particles moving too far invalidates every rank's lists (the
  // ghosts are its particles): rebuild together.
  // The near list likewise.
  int run_out[2] = {list_.needs_rebuild(p_) ? 1 : 0, use_near_ && near_.needs_rebuild(p_) ? 1 : 0};
  MPI_Allreduce(MPI_IN_PLACE, run_out, 2, MPI_INT, MPI_LOR, settings_.communicator);
  if (run_out[0]) {
    redistribute();
  } else {
    // Positions and velocities (m is constant, h is summed next), and the
    // switch's lagged input.
    std::vector<ParticleField> fields = {{&p_.x, 1}, {&p_.y, 1}, {&p_.z, 1}, {&p_.u, 1}, {&p_.v, 1}, {&p_.w, 1}};
    for (const auto& f : lagged_fields()) fields.push_back(f);
    exchange_->update_ghosts(fields);
    // A new near list, as wide as list_ can still give (all ranks the same
    // skin); without one list_ serves the passes until its rebuild. Which
    // list serves changes no result: each gives the passes the same pairs
    // in the same order.
    if (run_out[1]) {
      double moved = list_.largest_move(p_);
      MPI_Allreduce(MPI_IN_PLACE, &moved, 1, MPI_DOUBLE, MPI_MAX, settings_.communicator);
      const double skin = near_skin_after(moved);
      use_near_ = skin >= shortest_near_skin;
      if (use_near_) near_.build_within(list_, p_, kernel_->support(), skin, radius_);
    }
  }
  // The second half's divergence in the sweep, each chunk's while its
  // weights are in cache.
  const bool divergence_known = update_pairs(want_vorticity, continuity ? &divergence_ : nullptr);
  if (continuity) carry_depth(0.5 * dt, t_next, true, divergence_known);
  evaluate_forces(want_vorticity, t_next);
  kick(0.5 * dt);
  time_ += dt;
  ++steps_;
  // On the run's global step count, so a restarted run remaps where the
  // unsplit one does.
  if (settings_.scheme.remap_every > 0 && steps_ % settings_.scheme.remap_every == 0) {
    // The arrangement the particles reached, not the reference set's: a
    // diagnostic step records it as it was before the remap.
    if (want_vorticity) measure_disorder_now(disorder_before_remap_);
    disorder_step_ = want_vorticity ? steps_ : -1;
    remap(want_vorticity);
  }
  double fastest = fastest_signal_speed(p_, gravity_);
  MPI_Allreduce(MPI_IN_PLACE, &fastest, 1, MPI_DOUBLE, MPI_MAX, settings_.communicator);
  last_cfl_ = dt * fastest / H_;
}

void Simulation::measure_disorder_now(DiagnosticRecord& d) const {
  std::vector<double> deviation, moment, nearest;
  if (pairs().complete()) {
    particle_disorder(p_, pairs(), kernel_->value(0.0), H_, radius_, deviation, moment, nearest);
  } else {
    // A step that did not want the diagnostics left c_ij and q_ij out.
    PairGeometry g = pairs();
    complete_pair_geometry(p_, *kernel_, radius_, g);
    particle_disorder(p_, g, kernel_->value(0.0), H_, radius_, deviation, moment, nearest);
  }
  measure_disorder(d, deviation, moment, nearest, global_particles_, spacing_, settings_.communicator);
}

DiagnosticRecord Simulation::diagnostics() const {
  std::vector<double> hs, f(p_.owned);
  if (terms_.topography) hs.resize(p_.owned);
  for (std::size_t i = 0; i < p_.owned; ++i) {
    const Vec3 X = p_.position(i);
    f[i] = 2.0 * omega_.dot(X) / radius_;
    if (terms_.topography) hs[i] = case_.topography(X);
  }
  std::vector<double> zeta = forces_.zeta;
  if (zeta.size() < p_.owned) zeta.assign(p_.owned, 0.0);
  DiagnosticRecord d = measure_invariants(p_, zeta, hs, f, gravity_, settings_.communicator);
  if (terms_.momentum) {
    DiagnosticRecord disorder;
    if (disorder_step_ == steps_) disorder = disorder_before_remap_;
    else measure_disorder_now(disorder);
    d.has_disorder = true;
    d.kernel_sum_rms = disorder.kernel_sum_rms;
    d.kernel_sum_max = disorder.kernel_sum_max;
    d.first_moment_rms = disorder.first_moment_rms;
    d.first_moment_max = disorder.first_moment_max;
    d.spacing_min_over_mean = disorder.spacing_min_over_mean;
  }
  d.time = time_;
  d.cfl_max = last_cfl_;
  return d;
}

} // namespace sphsw
