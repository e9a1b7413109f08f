#include <rocksweep/common/progress.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include <unistd.h>

namespace rocksweep::common {

ProgressLine::ProgressLine(std::ostream& err, bool quiet, std::string suffix)
    : err_(err), quiet_(quiet), tty_(isatty(STDERR_FILENO) == 1), suffix_(std::move(suffix)) {}

std::chrono::milliseconds ProgressLine::every() const {
  return tty_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(10000);
}

std::string ProgressLine::clock(double s) {
  if (!(s >= 0) || s > 1e8) return "--:--";
  const auto t = static_cast<long long>(s + 0.5);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

namespace {

// Solves A x = b (n x n, row-major) by Gaussian elimination with partial pivoting; false when A
// is singular.
bool solve(std::vector<double>& a, std::vector<double>& b, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t pivot = i;
    for (std::size_t r = i + 1; r < n; ++r)
      if (std::abs(a[r * n + i]) > std::abs(a[pivot * n + i])) pivot = r;
    if (std::abs(a[pivot * n + i]) < 1e-12) return false;
    for (std::size_t c = 0; c < n; ++c) std::swap(a[i * n + c], a[pivot * n + c]);
    std::swap(b[i], b[pivot]);
    for (std::size_t r = 0; r < n; ++r) {
      if (r == i) continue;
      const double f = a[r * n + i] / a[i * n + i];
      for (std::size_t c = 0; c < n; ++c) a[r * n + c] -= f * a[i * n + c];
      b[r] -= f * b[i];
    }
  }
  for (std::size_t i = 0; i < n; ++i) b[i] /= a[i * n + i];
  return true;
}

}  // namespace

void EtaModel::queued(const std::string& group, const std::vector<double>& features) {
  Group& g = groups_[group];
  g.features = features;
  ++g.queued;
}

void EtaModel::started(const std::string& job, const std::string& group, double now_s) {
  Group& g = groups_[group];
  if (g.queued > 0) --g.queued;
  running_[job] = {group, now_s};
}

void EtaModel::finished(const std::string& job, double now_s) {
  const auto it = running_.find(job);
  if (it == running_.end()) return;
  Group& g = groups_[it->second.group];
  g.sum_s += now_s - it->second.start_s;
  ++g.n;
  ++finished_;
  running_.erase(it);
}

double EtaModel::etaSeconds(double now_s, std::size_t unannounced) const {
  std::size_t waiting = unannounced;
  for (const auto& [name, g] : groups_) waiting += g.queued;
  if (finished_ == 0 || (finished_ < workers_ && waiting > 0)) return -1.0;
  std::vector<const Group*> measured;
  double mean_s = 0.0, max_s = 0.0;
  for (const auto& [name, g] : groups_)
    if (g.n > 0) {
      measured.push_back(&g);
      mean_s += g.sum_s / static_cast<double>(g.n);
      max_s = std::max(max_s, g.sum_s / static_cast<double>(g.n));
    }
  mean_s /= static_cast<double>(measured.size());
  // The features the fit can use: those the measured groups vary in. One the groups still to run
  // vary in, more than twice as widely as the measured ones, leaves the model unknown.
  const std::size_t dims = measured.front()->features.size();
  std::vector<std::size_t> used;
  for (std::size_t d = 0; d < dims; ++d) {
    double lo = INFINITY, hi = -INFINITY, all_lo = INFINITY, all_hi = -INFINITY;
    for (const auto& [name, g] : groups_) {
      if (g.features.size() != dims) continue;
      const double f = g.features[d];
      if (g.n > 0) lo = std::min(lo, f), hi = std::max(hi, f);
      all_lo = std::min(all_lo, f), all_hi = std::max(all_hi, f);
    }
    if (all_hi > all_lo && !(hi - lo > 0.5 * (all_hi - all_lo))) return -1.0;
    if (hi > lo) used.push_back(d);
  }
  // log(cost + floor) = c0 + sum c_d f_d over the measured groups; the floor keeps jobs that cost
  // nothing (a block that never breaks) from pulling the fit to -infinity.
  const double floor_s = std::max(0.01 * mean_s, 1e-3);
  const std::size_t k = used.size() + 1;
  std::vector<double> coef;
  if (!used.empty()) {
    if (measured.size() < k + 1) return -1.0;
    std::vector<double> ata(k * k, 0.0), aty(k, 0.0), x(k);
    for (const Group* g : measured) {
      x[0] = 1.0;
      for (std::size_t i = 0; i < used.size(); ++i) x[i + 1] = g->features[used[i]];
      const double y = std::log(g->sum_s / static_cast<double>(g->n) + floor_s);
      for (std::size_t r = 0; r < k; ++r) {
        aty[r] += x[r] * y;
        for (std::size_t c = 0; c < k; ++c) ata[r * k + c] += x[r] * x[c];
      }
    }
    if (!solve(ata, aty, k)) return -1.0;
    coef = aty;
  }
  auto cost = [&](const Group& g) {
    if (g.n > 0) return g.sum_s / static_cast<double>(g.n);
    if (coef.empty() || g.features.size() != dims) return mean_s;
    double log_cost = coef[0];
    for (std::size_t i = 0; i < used.size(); ++i) log_cost += coef[i + 1] * g.features[used[i]];
    return std::clamp(std::exp(log_cost) - floor_s, 0.0, 10.0 * max_s);  // no wild extrapolation
  };
  double work_s = static_cast<double>(unannounced) * mean_s, longest_s = 0.0;
  for (const auto& [name, g] : groups_)
    if (g.queued > 0) work_s += static_cast<double>(g.queued) * cost(g);
  for (const auto& [job, r] : running_) {
    const double left_s = std::max(cost(groups_.at(r.group)) - (now_s - r.start_s), 0.0);
    work_s += left_s;
    longest_s = std::max(longest_s, left_s);
  }
  return std::max(work_s / static_cast<double>(workers_), longest_s);
}

void ProgressLine::show(const ProgressCounts& p) {
  if (quiet_) return;
  const std::size_t finished = p.done + p.failed;
  const double rate = p.elapsed_s > 0 ? static_cast<double>(finished) / p.elapsed_s : 0;
  const std::string eta = p.eta_s < 0 ? std::string("unknown") : clock(p.eta_s) + (p.more_may_come ? " for the queued jobs" : "");
  char line[256];
  std::snprintf(line, sizeof line, "%zu/%zu done, %zu failed, %zu running, %.3g jobs/s, elapsed %s, ETA %s", p.done, p.total,
                p.failed, p.running, rate, clock(p.elapsed_s).c_str(), eta.c_str());
  if (tty_) {
    constexpr int kWidth = 30;
    const int fill = p.total ? static_cast<int>(kWidth * finished / p.total) : kWidth;
    err_ << "\r[" << std::string(static_cast<std::size_t>(fill), '#') << std::string(static_cast<std::size_t>(kWidth - fill), '.')
         << "] " << line << "\033[K" << std::flush;
    drawn_ = true;
  } else {
    err_ << "progress: " << line << suffix_ << "\n" << std::flush;
  }
}

void ProgressLine::finish() {
  if (!quiet_ && tty_ && drawn_) err_ << "\n";
  drawn_ = false;
}

}  // namespace rocksweep::common
