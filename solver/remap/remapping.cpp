#include "solver/remap/remapping.hpp"

#include "solver/base/geometry.hpp"
#include "solver/remap/mass_fit.hpp"
#include "solver/approximation/mls_reconstruction.hpp"
#include "solver/neighbours/neighbour_list.hpp"
#include "solver/parallel/particle_exchange.hpp"

#include <numeric>
#include <stdexcept>
#include <string>

namespace sphsw {

namespace {

Particles at_points(const std::vector<Vec3>& points, double radius) {
  Particles p;
  p.resize(points.size());
  p.owned = points.size();
  for (std::size_t k = 0; k < points.size(); ++k) {
    p.id[k] = static_cast<std::int64_t>(k);
    p.set_position(k, radius * points[k]);
    p.set_velocity(k, Vec3::Zero());
  }
  return p;
}

// The first 'mine' values of every rank, with their ids, on every rank and
// placed by id (ids 0..n-1, each held by exactly one rank). Collective.
std::vector<double> gathered_by_id(const std::vector<std::int64_t>& id, const std::vector<double>& value,
                                   std::size_t mine, std::size_t n, MPI_Comm comm, const char* caller) {
  int ranks = 1;
  MPI_Comm_size(comm, &ranks);
  const int here = static_cast<int>(mine);
  std::vector<int> count(ranks), offset(ranks, 0);
  MPI_Allgather(&here, 1, MPI_INT, count.data(), 1, MPI_INT, comm);
  for (int r = 1; r < ranks; ++r) offset[r] = offset[r - 1] + count[r - 1];
  if (static_cast<std::size_t>(offset[ranks - 1] + count[ranks - 1]) != n)
    throw std::logic_error(std::string(caller) + ": the ranks' particles are not the reference set");
  std::vector<std::int64_t> ids(n);
  std::vector<double> values(n), placed(n, 0.0);
  MPI_Allgatherv(id.data(), here, MPI_INT64_T, ids.data(), count.data(), offset.data(), MPI_INT64_T, comm);
  MPI_Allgatherv(value.data(), here, MPI_DOUBLE, values.data(), count.data(), offset.data(), MPI_DOUBLE, comm);
  for (std::size_t k = 0; k < n; ++k) placed[static_cast<std::size_t>(ids[k])] = values[k];
  return placed;
}

} // namespace

ReferenceSet make_reference_set(std::vector<Vec3> points, Particles& p, const NeighbourList& list,
                                const SphericalKernel& kernel, double radius, MPI_Comm comm,
                                const GhostRefresh& refresh_ghosts) {
  ReferenceSet r;
  r.points = std::move(points);
  const std::size_t n = r.points.size();
  r.volume_fit = fit_masses(p, list, kernel, radius, std::vector<double>(p.owned, 1.0), comm, refresh_ghosts);
  r.volume = gathered_by_id(p.id, p.m, p.owned, n, comm, "make_reference_set");
  return r;
}

ReferenceSet make_reference_set(std::vector<Vec3> points, const SphericalKernel& kernel, double radius, double skin,
                                const DomainDecomposition& decomposition, MPI_Comm comm) {
  const double search_angle = kernel.support() * (1 + skin) / radius;
  if (decomposition.halo_angle() < search_angle)
    throw std::logic_error("make_reference_set: the decomposition's ghost depth is below the search radius");
  Particles p = at_points(points, radius);
  ParticleExchange exchange(comm);
  exchange.select_owned(p, {}, decomposition, radius);
  exchange.build_ghosts(p, {}, decomposition, search_angle, radius);
  NeighbourList list;
  list.build(p, kernel.support(), skin, radius);
  return make_reference_set(std::move(points), p, list, kernel, radius, comm,
                            [&](std::vector<double>& x) { exchange.update_ghosts({{&x, 1}}); });
}

ReferenceSet make_reference_set(std::vector<Vec3> points, const SphericalKernel& kernel, double radius,
                                double skin) {
  const DomainDecomposition one_rank(kernel.support() * (1 + skin) / radius, 1);
  return make_reference_set(std::move(points), kernel, radius, skin, one_rank, MPI_COMM_SELF);
}

Particles remap_to_reference_set(const Particles& flow, const ReferenceSet& reference,
                                 const std::vector<std::size_t>& wanted, MPI_Comm comm,
                                 const SphericalKernel& kernel, double radius, double smoothing_length,
                                 double skin, const RemapMethod& method, const std::vector<double>& flow_bottom,
                                 const std::vector<double>& wanted_bottom, RemapOutcome& outcome) {
  const std::size_t n = reference.points.size(), mine = wanted.size();
  const bool topography = !flow_bottom.empty();
  if (!wanted_bottom.empty() && wanted_bottom.size() != mine)
    throw std::logic_error("remap: the reference particles' hs do not match them");
  std::vector<Vec3> unit(flow.owned);
  for (std::size_t j = 0; j < flow.owned; ++j) unit[j] = flow.position(j) / radius;
  const MlsReconstruction mls(unit, kernel, radius, smoothing_length, method.degree);
  // The carried fields: the free surface h + hs and the Cartesian velocity.
  std::vector<double> surface(flow.owned);
  for (std::size_t j = 0; j < flow.owned; ++j) surface[j] = flow.h[j] + (topography ? flow_bottom[j] : 0.0);
  std::vector<double> u = flow.u, v = flow.v, w = flow.w;
  if (method.twicing) {
    // Twiced only where this rank's reference particles read the flow (all
    // of it when this rank remaps the whole set).
    std::vector<char> used;
    if (mine < n) {
      used.assign(flow.owned, 0);
      for (std::size_t k : wanted) mls.mark_support(reference.points[k], used);
    }
    mls.twice({&surface, &u, &v, &w}, mine < n ? &used : nullptr);
  }
  Particles fresh;
  fresh.resize(mine);
  fresh.owned = mine;
  std::vector<Vec3> queries(mine);
  for (std::size_t q = 0; q < mine; ++q) queries[q] = reference.points[wanted[q]];
  mls.weights_at(queries, [&](std::size_t q, const std::vector<std::uint32_t>& index,
                              const std::vector<double>& weight) {
    const std::size_t k = wanted[q];
    if (index.empty())
      throw std::runtime_error("remap: no particle of the flow near reference particle " + std::to_string(k));
    double h = 0;
    Vec3 U = Vec3::Zero();
    for (std::size_t t = 0; t < index.size(); ++t) {
      const std::uint32_t j = index[t];
      h += weight[t] * surface[j];
      U += weight[t] * Vec3(u[j], v[j], w[j]);
    }
    fresh.id[q] = static_cast<std::int64_t>(k);
    fresh.set_position(q, radius * reference.points[k]);
    fresh.h[q] = h - (wanted_bottom.empty() ? 0.0 : wanted_bottom[q]);
    fresh.set_velocity(q, tangent_part(U, reference.points[k]));
  });
  outcome.fallbacks = mls.fallbacks();
  if (method.summation) {
    if (mine != n) throw std::logic_error("remap: the summation depth's mass refit needs the whole set on each rank");
    NeighbourList list;
    list.build(fresh, kernel.support(), skin, radius);
    fit_masses(fresh, list, kernel, radius, fresh.h);
  } else {
    for (std::size_t q = 0; q < mine; ++q) fresh.m[q] = reference.volume[wanted[q]] * fresh.h[q];
  }
  // Both totals in id order (the flow's ids are a permutation of 0..n-1,
  // every rank's new masses are gathered): the same figure on every rank and
  // at every rank count.
  std::vector<double> old_mass(n, 0.0);
  for (std::size_t j = 0; j < flow.owned; ++j) old_mass[static_cast<std::size_t>(flow.id[j])] = flow.m[j];
  const std::vector<double> new_mass = gathered_by_id(fresh.id, fresh.m, mine, n, comm, "remap");
  double before = 0, after = 0;
  for (std::size_t k = 0; k < n; ++k) {
    before += old_mass[k];
    after += new_mass[k];
  }
  outcome.mass_scale = before / after;
  for (std::size_t q = 0; q < mine; ++q) {
    fresh.m[q] *= outcome.mass_scale;
    if (!method.summation) fresh.h[q] *= outcome.mass_scale;
  }
  return fresh;
}

Particles remap_to_reference_set(const Particles& flow, const ReferenceSet& reference,
                                 const SphericalKernel& kernel, double radius, double smoothing_length,
                                 double skin, const RemapMethod& method, const std::vector<double>& flow_bottom,
                                 const std::vector<double>& reference_bottom, RemapOutcome& outcome) {
  std::vector<std::size_t> all(reference.points.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  return remap_to_reference_set(flow, reference, all, MPI_COMM_SELF, kernel, radius, smoothing_length, skin, method,
                                flow_bottom, reference_bottom, outcome);
}

} // namespace sphsw
