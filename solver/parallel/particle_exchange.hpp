// Particles between ranks, over plain MPI: migration to the rank that owns
// their cell, ghost copies within the search radius of another rank's cells,
// refreshes of those copies, and the gather of all particles for output.
//
// Ghosts are found by cells, exactly: particle P is copied to rank s when
// one of the cells the neighbour search would visit for P's cap of radius
// rho belongs to s. Every particle of s within rho of P lies in such a cell,
// so the copies are complete (and the superset is at most the cap's
// lat-lon bounding box).
#pragma once

#include "solver/parallel/domain_decomposition.hpp"
#include "solver/particles/particle_arrays.hpp"

#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace sphsw {

// A per-particle array of 'width' doubles per particle, carried along with
// the particles (the lagged inputs of the viscosity switch, for example).
struct ParticleField {
  std::vector<double>* values;
  int width;
};

struct ExchangeStatistics {
  std::size_t neighbour_ranks = 0;      // ranks this one exchanges ghosts with
  std::size_t ghosts = 0;               // ghost copies held here
  std::size_t ghosts_sent = 0;          // copies of owned particles sent away
  // Sent since the start: ghost refreshes (every step) and the all-to-all
  // exchanges of migration and ghost building (at list rebuilds).
  long long refresh_messages = 0, refresh_bytes = 0;
  long long rebuild_messages = 0, rebuild_bytes = 0;
  long long migrated = 0;               // particles sent away by migrations
  double seconds = 0;                   // wall seconds inside exchanges
};

// The order migrate() stores owned particles in, for memory locality in the
// pair loops: by the curve position of their cells, then by id. order[k] is
// the index of the k-th; curve[i] and id[i] are particle i's.
template <class Id>
std::vector<std::size_t> storage_order(const std::vector<std::size_t>& curve, const std::vector<Id>& id) {
  std::vector<std::size_t> order(curve.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return curve[a] != curve[b] ? curve[a] < curve[b] : id[a] < id[b];
  });
  return order;
}

class ParticleExchange {
public:
  explicit ParticleExchange(MPI_Comm comm);

  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  MPI_Comm communicator() const { return comm_; }

  // Keeps the owned particles of this rank from a set replicated on every
  // rank (at start and restart), with their fields.
  void select_owned(Particles& p, const std::vector<ParticleField>& fields, const DomainDecomposition& d,
                    double radius) const;
  // Moves every owned particle to the rank that owns its cell; drops ghosts.
  // The owned particles are then in storage_order().
  void migrate(Particles& p, const std::vector<ParticleField>& fields, const DomainDecomposition& d,
               double radius);
  // Appends ghost copies of other ranks' particles within rho [rad] of this
  // rank's cells (call after migrate, or on owned particles only).
  void build_ghosts(Particles& p, const std::vector<ParticleField>& fields, const DomainDecomposition& d,
                    double rho, double radius);
  // Refreshes the ghost copies of these per-particle arrays from their
  // owners (same ghosts as the last build_ghosts).
  void update_ghosts(const std::vector<ParticleField>& fields);

  // The owned particles' ids and fields (any per-particle arrays, the
  // Particles' own included: particle_fields()) gathered on 'root' in
  // global-id order; empty elsewhere.
  void gather(const Particles& p, const std::vector<ParticleField>& fields, int root,
              std::vector<std::int64_t>& ids, std::vector<std::vector<double>>& gathered) const;

  ExchangeStatistics statistics() const;

private:
  void exchange_records(const std::vector<std::vector<double>>& outgoing, std::vector<double>& incoming,
                        std::vector<int>& incoming_counts);

  MPI_Comm comm_;
  int rank_ = 0, ranks_ = 1;
  std::size_t owned_ = 0; // owned particles at the last build_ghosts
  // Ghost plan: owned particles sent to each neighbour; ghost slots received
  // from each, contiguous after the owned particles.
  std::vector<int> send_ranks_, recv_ranks_;
  std::vector<std::vector<std::uint32_t>> send_index_;
  std::vector<std::size_t> recv_offset_, recv_count_;
  ExchangeStatistics stats_;
};

// The Particles arrays (x, y, z, u, v, w, m, h) as fields; the const
// overload is for gather(), which only reads them.
std::vector<ParticleField> particle_fields(Particles& p);
std::vector<ParticleField> particle_fields(const Particles& p);

} // namespace sphsw
