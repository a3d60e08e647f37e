#include "solver/parallel/particle_exchange.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace sphsw {

std::vector<ParticleField> particle_fields(Particles& p) {
  return {{&p.x, 1}, {&p.y, 1}, {&p.z, 1}, {&p.u, 1}, {&p.v, 1}, {&p.w, 1}, {&p.m, 1}, {&p.h, 1}};
}

std::vector<ParticleField> particle_fields(const Particles& p) {
  // Read-only use (gather): the fields are not written through.
  return particle_fields(const_cast<Particles&>(p));
}

namespace {

int record_width(const std::vector<ParticleField>& fields) {
  int w = 1; // the id
  for (const auto& f : fields) w += f.width;
  return w;
}

// Appends particle i's record: its id (exact in a double below 2^53), then
// each field's values.
void pack(const Particles& p, const std::vector<ParticleField>& fields, std::size_t i, std::vector<double>& out) {
  out.push_back(static_cast<double>(p.id[i]));
  for (const auto& f : fields)
    for (int c = 0; c < f.width; ++c) out.push_back((*f.values)[f.width * i + c]);
}

void unpack(Particles& p, const std::vector<ParticleField>& fields, std::size_t i, const double* record) {
  p.id[i] = static_cast<std::int64_t>(record[0]);
  std::size_t k = 1;
  for (const auto& f : fields)
    for (int c = 0; c < f.width; ++c) (*f.values)[f.width * i + c] = record[k++];
}

// Resizes the particles and every extra field to n particles.
void resize_all(Particles& p, const std::vector<ParticleField>& extra, std::size_t n) {
  p.resize(n);
  for (const auto& f : extra) f.values->resize(static_cast<std::size_t>(f.width) * n);
}

std::vector<ParticleField> with_particles(Particles& p, const std::vector<ParticleField>& extra) {
  auto all = particle_fields(p);
  all.insert(all.end(), extra.begin(), extra.end());
  return all;
}

// Moves entry from[k] to k for k = 0..count-1 (from[k] >= k, increasing).
void compact(Particles& p, const std::vector<ParticleField>& all, const std::vector<std::size_t>& from) {
  for (std::size_t k = 0; k < from.size(); ++k) {
    const std::size_t i = from[k];
    if (i == k) continue;
    p.id[k] = p.id[i];
    for (const auto& f : all)
      for (int c = 0; c < f.width; ++c) (*f.values)[f.width * k + c] = (*f.values)[f.width * i + c];
  }
}

class Stopwatch {
public:
  explicit Stopwatch(double& total) : total_(total), start_(std::chrono::steady_clock::now()) {}
  ~Stopwatch() { total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

private:
  double& total_;
  std::chrono::steady_clock::time_point start_;
};

int checked_int(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("particle exchange: a message of more than 2^31 values (use more ranks)");
  return static_cast<int>(n);
}

} // namespace

ParticleExchange::ParticleExchange(MPI_Comm comm) : comm_(comm) {
  MPI_Comm_rank(comm_, &rank_);
  MPI_Comm_size(comm_, &ranks_);
}

void ParticleExchange::select_owned(Particles& p, const std::vector<ParticleField>& extra,
                                    const DomainDecomposition& d, double radius) const {
  const auto all = with_particles(p, extra);
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < p.size(); ++i)
    if (d.owner_of(p.position(i) / radius) == rank_) keep.push_back(i);
  compact(p, all, keep);
  resize_all(p, extra, keep.size());
  p.owned = keep.size();
}

void ParticleExchange::exchange_records(const std::vector<std::vector<double>>& outgoing,
                                        std::vector<double>& incoming, std::vector<int>& incoming_counts) {
  std::vector<int> send_counts(ranks_), send_displs(ranks_, 0), recv_displs(ranks_, 0);
  incoming_counts.assign(ranks_, 0);
  std::size_t total_out = 0;
  for (int r = 0; r < ranks_; ++r) {
    send_counts[r] = checked_int(outgoing[r].size());
    send_displs[r] = checked_int(total_out);
    total_out += outgoing[r].size();
    if (r != rank_ && send_counts[r] > 0) {
      ++stats_.rebuild_messages;
      stats_.rebuild_bytes += static_cast<long long>(sizeof(double)) * send_counts[r];
    }
  }
  std::vector<double> flat;
  flat.reserve(total_out);
  for (const auto& o : outgoing) flat.insert(flat.end(), o.begin(), o.end());
  MPI_Alltoall(send_counts.data(), 1, MPI_INT, incoming_counts.data(), 1, MPI_INT, comm_);
  std::size_t total_in = 0;
  for (int r = 0; r < ranks_; ++r) {
    recv_displs[r] = checked_int(total_in);
    total_in += static_cast<std::size_t>(incoming_counts[r]);
  }
  incoming.resize(total_in);
  MPI_Alltoallv(flat.data(), send_counts.data(), send_displs.data(), MPI_DOUBLE, incoming.data(),
                incoming_counts.data(), recv_displs.data(), MPI_DOUBLE, comm_);
}

void ParticleExchange::migrate(Particles& p, const std::vector<ParticleField>& extra, const DomainDecomposition& d,
                               double radius) {
  Stopwatch watch(stats_.seconds);
  resize_all(p, extra, p.owned); // ghosts are rebuilt afterwards
  const auto all = with_particles(p, extra);
  const int width = record_width(all);
  std::vector<std::vector<double>> outgoing(ranks_);
  std::vector<std::size_t> keep, kept_cell;
  for (std::size_t i = 0; i < p.owned; ++i) {
    const std::size_t cell = d.cells().cell_of(p.position(i) / radius);
    const int dest = d.owner_of_cell(cell);
    if (dest == rank_) {
      keep.push_back(i);
      kept_cell.push_back(cell);
    } else {
      pack(p, all, i, outgoing[dest]);
      ++stats_.migrated;
    }
  }
  std::vector<double> incoming;
  std::vector<int> counts;
  exchange_records(outgoing, incoming, counts);
  compact(p, all, keep);
  const std::size_t arrived = incoming.size() / static_cast<std::size_t>(width);
  const std::size_t n = keep.size() + arrived;
  resize_all(p, extra, n);
  for (std::size_t k = 0; k < arrived; ++k) unpack(p, all, keep.size() + k, &incoming[k * width]);
  p.owned = n;
  // Owned particles in storage_order() (the results do not depend on it).
  std::vector<std::size_t> key(n);
  for (std::size_t i = 0; i < n; ++i)
    key[i] = d.curve_position(i < keep.size() ? kept_cell[i] : d.cells().cell_of(p.position(i) / radius));
  const std::vector<std::size_t> order = storage_order(key, p.id);
  p.permute(order);
  for (const auto& f : extra) {
    std::vector<double> moved(f.values->size());
    for (std::size_t k = 0; k < n; ++k)
      std::copy_n(f.values->begin() + f.width * order[k], f.width, moved.begin() + f.width * k);
    *f.values = std::move(moved);
  }
}

void ParticleExchange::build_ghosts(Particles& p, const std::vector<ParticleField>& extra,
                                    const DomainDecomposition& d, double rho, double radius) {
  Stopwatch watch(stats_.seconds);
  if (rho > d.halo_angle()) throw std::logic_error("build_ghosts: rho exceeds the decomposition's ghost depth");
  resize_all(p, extra, p.owned);
  const auto all = with_particles(p, extra);
  const int width = record_width(all);
  owned_ = p.owned;
  send_index_.assign(ranks_, {});
  std::vector<std::size_t> stamp(ranks_, 0);
  std::vector<std::vector<double>> outgoing(ranks_);
  for (std::size_t i = 0; i < owned_; ++i) {
    if (d.interior(d.cells().cell_of(p.position(i) / radius))) continue; // no rank is near
    d.cells().for_each_cell_in_cap(p.position(i) / radius, rho, [&](std::size_t cell) {
      const int r = d.owner_of_cell(cell);
      if (r == rank_ || stamp[r] == i + 1) return;
      stamp[r] = i + 1;
      send_index_[r].push_back(static_cast<std::uint32_t>(i));
      pack(p, all, i, outgoing[r]);
    });
  }
  std::vector<double> incoming;
  std::vector<int> counts;
  exchange_records(outgoing, incoming, counts);
  const std::size_t ghosts = incoming.size() / static_cast<std::size_t>(width);
  resize_all(p, extra, owned_ + ghosts);
  for (std::size_t k = 0; k < ghosts; ++k) unpack(p, all, owned_ + k, &incoming[k * width]);
  send_ranks_.clear();
  recv_ranks_.clear();
  recv_offset_.assign(ranks_, 0);
  recv_count_.assign(ranks_, 0);
  std::size_t offset = owned_;
  stats_.ghosts_sent = 0;
  for (int r = 0; r < ranks_; ++r) {
    if (!send_index_[r].empty()) send_ranks_.push_back(r);
    stats_.ghosts_sent += send_index_[r].size();
    recv_count_[r] = static_cast<std::size_t>(counts[r]) / static_cast<std::size_t>(width);
    recv_offset_[r] = offset;
    offset += recv_count_[r];
    if (recv_count_[r] > 0) recv_ranks_.push_back(r);
  }
  stats_.ghosts = ghosts;
  std::vector<int> neighbours(send_ranks_);
  neighbours.insert(neighbours.end(), recv_ranks_.begin(), recv_ranks_.end());
  std::sort(neighbours.begin(), neighbours.end());
  stats_.neighbour_ranks = static_cast<std::size_t>(std::unique(neighbours.begin(), neighbours.end()) - neighbours.begin());
}

void ParticleExchange::update_ghosts(const std::vector<ParticleField>& fields) {
  if (send_ranks_.empty() && recv_ranks_.empty()) return;
  Stopwatch watch(stats_.seconds);
  int width = 0;
  for (const auto& f : fields) width += f.width;
  constexpr int tag = 61;
  std::vector<std::vector<double>> in(recv_ranks_.size()), out(send_ranks_.size());
  std::vector<MPI_Request> requests;
  requests.reserve(in.size() + out.size());
  for (std::size_t k = 0; k < recv_ranks_.size(); ++k) {
    const int r = recv_ranks_[k];
    in[k].resize(recv_count_[r] * width);
    requests.emplace_back();
    MPI_Irecv(in[k].data(), checked_int(in[k].size()), MPI_DOUBLE, r, tag, comm_, &requests.back());
  }
  for (std::size_t k = 0; k < send_ranks_.size(); ++k) {
    const int r = send_ranks_[k];
    auto& buffer = out[k];
    buffer.reserve(send_index_[r].size() * width);
    for (const std::uint32_t i : send_index_[r])
      for (const auto& f : fields)
        for (int c = 0; c < f.width; ++c) buffer.push_back((*f.values)[f.width * i + c]);
    requests.emplace_back();
    MPI_Isend(buffer.data(), checked_int(buffer.size()), MPI_DOUBLE, r, tag, comm_, &requests.back());
    ++stats_.refresh_messages;
    stats_.refresh_bytes += static_cast<long long>(sizeof(double) * buffer.size());
  }
  MPI_Waitall(static_cast<int>(requests.size()), requests.data(), MPI_STATUSES_IGNORE);
  for (const auto& f : fields) {
    const std::size_t needed = static_cast<std::size_t>(f.width) * (owned_ + stats_.ghosts);
    if (f.values->size() < needed) f.values->resize(needed);
  }
  for (std::size_t k = 0; k < recv_ranks_.size(); ++k) {
    const int r = recv_ranks_[k];
    std::size_t q = 0;
    for (std::size_t g = 0; g < recv_count_[r]; ++g) {
      const std::size_t i = recv_offset_[r] + g;
      for (const auto& f : fields)
        for (int c = 0; c < f.width; ++c) (*f.values)[f.width * i + c] = in[k][q++];
    }
  }
}

void ParticleExchange::gather(const Particles& p, const std::vector<ParticleField>& fields, int root,
                              std::vector<std::int64_t>& ids, std::vector<std::vector<double>>& gathered) const {
  const int width = record_width(fields);
  std::vector<double> local;
  local.reserve(p.owned * width);
  for (std::size_t i = 0; i < p.owned; ++i) pack(p, fields, i, local);
  const int count = checked_int(local.size());
  std::vector<int> counts(rank_ == root ? ranks_ : 0), displs(rank_ == root ? ranks_ : 0);
  MPI_Gather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, root, comm_);
  std::vector<double> all;
  if (rank_ == root) {
    std::size_t total = 0;
    for (int r = 0; r < ranks_; ++r) {
      displs[r] = checked_int(total);
      total += static_cast<std::size_t>(counts[r]);
    }
    all.resize(total);
  }
  MPI_Gatherv(local.data(), count, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, root, comm_);
  ids.clear();
  gathered.assign(fields.size(), {});
  if (rank_ != root) return;
  const std::size_t n = all.size() / static_cast<std::size_t>(width);
  // In id order. The ids of a whole set are 0..n-1 (every remap gathers
  // one): each record then goes straight to its place; otherwise (or should
  // an id repeat) a sort.
  std::vector<std::size_t> order(n, n);
  bool placed = true;
  for (std::size_t k = 0; k < n && placed; ++k) {
    const double id = all[k * width];
    placed = id >= 0 && id < static_cast<double>(n) && order[static_cast<std::size_t>(id)] == n;
    if (placed) order[static_cast<std::size_t>(id)] = k;
  }
  if (!placed) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return all[a * width] < all[b * width]; });
  }
  ids.resize(n);
  for (std::size_t f = 0; f < fields.size(); ++f) gathered[f].resize(n * fields[f].width);
  for (std::size_t k = 0; k < n; ++k) {
    const double* record = &all[order[k] * width];
    ids[k] = static_cast<std::int64_t>(record[0]);
    std::size_t q = 1;
    for (std::size_t f = 0; f < fields.size(); ++f)
      for (int c = 0; c < fields[f].width; ++c) gathered[f][k * fields[f].width + c] = record[q++];
  }
}

ExchangeStatistics ParticleExchange::statistics() const { return stats_; }

} // namespace sphsw
