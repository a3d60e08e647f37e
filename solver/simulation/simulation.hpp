// One SPH shallow-water run of a case: particles, their neighbours, the
// forces and the constrained time integrator.
//
// Equations (docs/design/method.md, Cartesian form with the multiplier eliminated):
//   Dh/Dt = -h div_s u            (carried along the path with the least-squares
//                                  divergence, or the summation depth h_i = sum m_j W_ij)
//   Du/Dt = -f n x u - g grad_s(h + hs) - (|u|^2/a^2) X  (+ nu P lap_s u with --diffusion,
//                                  and Dh/Dt + nu lap_s (h + hs): solver/sph/diffusion.hpp)
//   DX/Dt = u, |X| = a
// Integration is kick-drift-kick: each half kick rotates u about n for the
// Coriolis term (its exact solution) around a kick by the tangent force; the
// drift is the exact geodesic motion with parallel transport, which carries
// the centripetal multiplier term. The scheme is time-reversible for a fixed
// step and keeps |X| = a and X . u = 0 to round-off. Every remap_every
// steps the flow is remapped onto the reference set (remapping.hpp).
//
// Advection-only cases (terms().momentum == false, W1): no SPH forces and no
// summation depth. Each particle moves with the prescribed wind
// case.prescribed_velocity(t, X) by classical RK4 with every stage projected
// back to |X| = a, and carries its tracer value h_i unchanged. Its volume is
// V_i = 4 pi a^2 / N (volumes()) and its mass m_i = V_i h_i, so the tracer
// integral sum m_i is conserved exactly; the grid interpolation takes V_i
// from volumes() since m_i / h_i is undefined where h_i = 0.
//
// In parallel (docs/design/parallel.md) each rank owns the particles of its cells
// of the domain decomposition and holds ghost copies of the others' within
// the search radius. Every pair sum runs over neighbours in global-id order
// and every global sum is reproducible_sums(), so the state is bitwise the
// same at any rank count. At set-up every rank computes the whole set's
// positions (a formula per point) and keeps its own with their ghosts; the
// volume or mass fit and the first forces are then parallel (each rank its
// rows). At a remap every rank gathers the whole flow and reconstructs its
// own reference particles from it (remapping.hpp).
#pragma once

#include "cases/case.hpp"
#include "solver/simulation/diagnostics.hpp"
#include "solver/parallel/domain_decomposition.hpp"
#include "solver/approximation/kernel.hpp"
#include "solver/remap/mass_fit.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/sph/pair_geometry.hpp"
#include "solver/sph/gradient_weights.hpp"
#include "solver/sph/divergence.hpp"
#include "solver/sph/pair_forces.hpp"
#include "solver/sph/twicing.hpp"
#include "solver/sph/disorder.hpp"
#include "solver/parallel/particle_exchange.hpp"
#include "solver/particles/particle_motion.hpp"
#include "solver/point_sets/quasi_uniform_points.hpp"
#include "solver/particles/particle_snapshot.hpp"
#include "solver/particles/particle_arrays.hpp"
#include "solver/remap/remapping.hpp"
#include "solver/sph/scheme_options.hpp"

#include <mpi.h>

#include <memory>
#include <vector>

namespace sphsw {

struct SimulationSettings {
  std::size_t particles = 10242;
  // Fibonacci: the icosahedral set's truncation error has the large-scale
  // pattern of its 20 faces (zonal wavenumbers near 5, whatever the set's
  // orientation), which seeds the Galewsky jet's barotropic instability:
  // unperturbed GAL, N = 10242, day 5 l2(h) 1.0e-2 icosahedral (also
  // rotated off the poles), 2.6e-4 Fibonacci (docs/measurements/accuracy.md).
  PointSetKind point_set = PointSetKind::fibonacci;
  // Disorder of the initial (and remap) set: each particle moved by this
  // fraction of the mean spacing (particle_set.hpp jittered_points).
  double jitter = 0;
  std::uint64_t jitter_seed = 1;
  SchemeOptions scheme;
  double cfl = 0.4; // Courant number on (sqrt(g h) + |u|) and H
  MPI_Comm communicator = MPI_COMM_WORLD;
  int rebalance_every = 10; // neighbour-list rebuilds between load re-balancing
};

// Wall seconds of the set-up's parts on this rank (MPI_Wtime): what the
// performance issue's set-up target is measured on.
struct SetupSeconds {
  double points = 0;     // the particle set and its spacing figures
  double fit = 0;        // the volume (or mass) fit, with its neighbour lists
  double distribute = 0; // ownership, ghosts and the local neighbour lists
  double forces = 0;     // the first pair geometry, weights and forces
};

struct InitialisationReport {
  PointSetQuality point_quality;
  SetupSeconds seconds;
  MassFitReport mass_fit;
  double mean_neighbours = 0; // within the support, self excluded
  double smoothing_length = 0, support = 0;
};

class Simulation {
public:
  Simulation(const Case& test_case, SimulationSettings settings);

  // Builds the particle set, fits the masses and evaluates the first forces.
  InitialisationReport initialise();
  // Continues from a snapshot of every particle (a restart): no mass fit and
  // no force evaluation, the snapshot holds the lagged state.
  InitialisationReport initialise(const ParticleSnapshot& state);

  // Every particle's state gathered on rank 'root' in global-id order (empty
  // elsewhere). Collective.
  ParticleSnapshot snapshot(int root = 0) const;

  // Largest stable step: the CFL rule's, and with diffusion at most the
  // diffusive limit (diffusive_time_step()). Collective.
  double stable_time_step() const;
  // The explicit diffusion's stable step from the current Laplacian
  // weights, 0.5 / (nu max_i sum_j |L_ij|) (a run with diffusion only). Collective.
  double diffusive_time_step() const;

  // Advances by dt. With want_vorticity the SPH vorticity of the new state is
  // computed too (diagnostic and output steps only: it costs a 3x3 product
  // per particle).
  void step(double dt, bool want_vorticity = false);

  double time() const { return time_; }
  void set_time(double t) { time_ = t; }
  long steps() const { return steps_; }
  double last_cfl() const { return last_cfl_; }

  // This rank's particles (owned, then ghosts).
  const Particles& particles() const { return p_; }
  Particles& particles() { return p_; }
  std::size_t global_particles() const { return global_particles_; }
  int rank() const { return exchange_->rank(); }
  int ranks() const { return exchange_->ranks(); }
  MPI_Comm communicator() const { return exchange_->communicator(); }
  // Communication figures of this rank, and the rebuilds and re-balancings.
  ExchangeStatistics exchange_statistics() const { return exchange_->statistics(); }
  long rebuilds() const { return rebuilds_; }
  // Remappings onto the reference set so far, and the largest |1 - s| of
  // their mass scale factors s (remapping.hpp).
  long remaps() const { return remaps_; }
  double largest_remap_mass_correction() const { return remap_mass_correction_; }
  // Least-squares gradient fits of this rank's particles that fell back to
  // a lower degree, summed over the run's pair updates.
  std::size_t gradient_fit_fallbacks() const { return gradient_fallbacks_; }
  const std::vector<double>& vorticity() const { return forces_.zeta; }
  // Particle volumes of an advection-only run; empty otherwise (V_i = m_i / h_i).
  const std::vector<double>& volumes() const { return volume_; }
  const Case& test_case() const { return case_; }
  const SimulationSettings& settings() const { return settings_; }
  const SphericalKernel& kernel() const { return *kernel_; }
  double smoothing_length() const { return H_; }
  const NeighbourList& neighbours() const { return list_; }
  // The pairs of the current positions and their weights (with diffusion,
  // the Laplacian's too): what the last step's passes read.
  const PairGeometry& pair_geometry() const { return pairs(); }
  // The Verlet skin this run uses, a fraction of the support (at most the
  // settings' skin: list_skin()).
  double skin() const { return skin_; }

  // Mass, energy, enstrophy, angular momentum, h bounds and CFL of the
  // current state (needs the vorticity: call after a step with
  // want_vorticity, or after initialise()). Collective.
  DiagnosticRecord diagnostics() const;

private:
  // Hands the replicated particle set to the ranks and builds the ghosts.
  void distribute(const std::vector<ParticleField>& replicated_fields);
  // Migration, re-balancing and new ghosts, at a neighbour-list rebuild.
  void redistribute();
  std::vector<ParticleField> lagged_fields();
  // The Verlet skin of this run from its initial flow's fastest particle
  // speed |u| and signal speed sqrt(g h) + |u| (SchemeOptions::skin).
  double list_skin(double fastest, double fastest_signal) const;
  double search_angle() const;
  // A fresh near list from list_, just built (none if skin_ is too small
  // for one).
  void refresh_near_list();
  // The pair geometry of the current positions (and the summation depth,
  // or for the continuity depth only the kernel sums), and the least-squares
  // gradient weights when the scheme uses them. The default scheme's steps
  // get the pairs, W_ij and g_ij of one sweep (pair_and_gradient_weights()),
  // a diagnostic step's completed with c_ij and q_ij. With 'divergence' the
  // sweep also gives div_s u of the current velocities there
  // (surface_divergence()'s bits) and update_pairs() returns true; false if
  // it has not (pairs remembered, or not swept).
  bool update_pairs(bool want_vorticity, std::vector<double>* divergence = nullptr);
  // Forces of the current pairs at time t (the time of the current
  // positions; a forced case's momentum source is taken there); refreshes
  // the ghosts' depths first.
  void evaluate_forces(bool want_vorticity, double t);
  // First and then the lagged viscosity-switch inputs (initialisation and
  // after a remap), at time_.
  void evaluate_initial_forces(bool want_vorticity);
  // Continuity depth over dt: h_i <- h_i exp(-div_s u_i dt), div_s u_i of
  // the current velocities at the current pairs (owned particles). A forced
  // case adds dt S(t, X_i), after the decay on the first half step
  // (source_first false) and before it on the second (source_first true):
  // see step(). 'divergence_known': divergence_ holds div_s u already.
  void carry_depth(double dt, double t, bool source_first, bool divergence_known = false);
  // nu lap_s (h + hs) of the current depths at the current pairs, into
  // depth_diffusion_ (owned particles; refreshes the ghosts' depths first).
  void depth_diffusion();
  void remap(bool want_vorticity);
  // remap()'s steps: the flow's fields twiced at this rank's particles (in
  // particle_fields()' order, the twiced values kept in 'twiced'); the whole
  // flow gathered on every rank in id order; the reference particles this
  // rank owns and their order (reference_owned_, at the first remap).
  std::vector<ParticleField> twiced_flow_fields(std::vector<std::vector<double>>& twiced, std::size_t& fallbacks);
  Particles gathered_flow(const std::vector<ParticleField>& fields);
  void own_reference_particles();
  // A forced case's sources F and S at the owned particles at time t
  // (Case::forcing()). A step wants them at (x^(n+1), t^(n+1)) three times:
  // the depth's second half, the momentum source and the next step's first
  // half (step()); they are evaluated once for a time and the positions
  // they were taken at, and again when either differs (a remap, a restart).
  struct SourcesAtParticles {
    double t = 0;
    std::vector<double> x, y, z;         // the positions they belong to
    std::vector<double> fx, fy, fz, s;   // F [m/s^2] and S [m/s]
  };
  const SourcesAtParticles& sources_at(double t);
  // The disorder measures of the current pairs into d (collective).
  void measure_disorder_now(DiagnosticRecord& d) const;
  // Sorts the (replicated) particles by neighbour-grid cell, so that
  // neighbours are near in memory; unit_points: their positions / a.
  void order_by_cell(const std::vector<Vec3>& unit_points);
  void kick(double dt);
  void drift(double dt);
  void advect(double dt); // advection-only cases: RK4 in the prescribed wind

  const Case& case_;
  SimulationSettings settings_;
  PhysicsTerms terms_;
  Vec3 omega_;
  double radius_, gravity_;
  double H_ = 0, spacing_ = 0;
  double skin_ = 0; // the run's Verlet skin (list_skin()), set by initialise()
  // Inputs of the viscosity switch, from the previous force evaluation, for
  // owned and ghost particles (ready once a first evaluation has set them).
  std::vector<double> switch_, velocity_gradient_;
  bool lagged_ready_ = false;
  std::vector<double> bottom_; // hs at the particles (cases with topography)
  std::unique_ptr<SphericalKernel> kernel_;
  Particles p_;
  NeighbourList list_;
  // The pair passes' list (pair_list()): list_'s pairs within the support
  // plus a skin of near_skin, rebuilt from list_ without a search when it
  // runs out; list_ lasts a remap cycle (its skin up to 1.0), and the pass
  // over its 4 listed pairs per pair in the support was a fifth of a W6 run.
  NeighbourList near_;
  bool use_near_ = false;
  // The largest near skin list_ can still give a near list of, when its
  // particles have moved up to 'moved' [m] since its build.
  double near_skin_after(double moved) const;
  const NeighbourList& pair_list() const { return use_near_ ? near_ : list_; }
  // near_ as built at list_'s remembered configuration reference_near_configuration_
  // (refresh_near_list()): every remap returns there, and a copy costs a
  // fifth of a build (about 0.2 kB per particle).
  NeighbourList reference_near_;
  std::uint64_t reference_near_configuration_ = 0;
  PairGeometry geometry_;
  // The pairs at the remembered configuration reference_pairs_configuration_
  // (update_pairs()), and whether they are the current ones (pairs()).
  // Up to 1.4 kB per particle more (52 bytes a pair, complete), to save a
  // pair pass and a fit per remap.
  PairGeometry reference_pairs_;
  std::uint64_t reference_pairs_configuration_ = 0;
  bool use_reference_pairs_ = false;
  const PairGeometry& pairs() const { return use_reference_pairs_ ? reference_pairs_ : geometry_; }
  PairForces forces_;
  std::vector<double> ax_, ay_, az_; // total tangent acceleration (no Coriolis)
  std::vector<double> volume_;       // advection-only cases: V_i
  std::vector<double> summed_depth_, divergence_; // continuity depth: scratch
  std::vector<double> surface_, depth_diffusion_; // diffusion: scratch
  SourcesAtParticles sources_;                    // forced cases: sources_at()
  ReferenceSet reference_;           // when remapping or carrying the depth
  // The decomposition of the reference set and this rank's ids in it, from
  // the first remap on (the continuity depth's remaps are parallel).
  std::unique_ptr<DomainDecomposition> reference_decomposition_;
  // In the order ParticleExchange::migrate() gives them (curve order of
  // their cells, then id), so that the remapped particles need no migration.
  std::vector<std::size_t> reference_owned_;
  long remaps_ = 0;
  // Disorder measured just before the remap of step disorder_step_ (-1: none).
  DiagnosticRecord disorder_before_remap_;
  long disorder_step_ = -1;
  double remap_mass_correction_ = 0;
  std::size_t gradient_fallbacks_ = 0;
  double time_ = 0;
  long steps_ = 0;
  double last_cfl_ = 0;
  std::size_t global_particles_ = 0;
  std::unique_ptr<ParticleExchange> exchange_;
  std::unique_ptr<DomainDecomposition> decomposition_;
  long rebuilds_ = 0;
};

} // namespace sphsw
