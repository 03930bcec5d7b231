#include "harness/sweep/sweep_runner.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>

#include "controller/number_text.hpp"
#include "harness/results/stats.hpp"
#include "robot/config/json_fields.hpp"
#include "robot/trace/csv.hpp"
#include "robot/trace/run_files.hpp"

namespace wabench::harness {
namespace {

namespace fs = std::filesystem;
using config::ConfigError;
// Result rows: the shortest exact text, a missing value (NaN) empty.
using controller::number_text_or_empty;
using trace::build_info;
using trace::config_hash;
using trace::kResultSchemaVersion;
using trace::RunFolderLock;
using trace::write_json_atomic;
using Clock = std::chrono::steady_clock;

const char* const kTimingsHeader[] = {"index", "trial_wall_s", "sim_time_s", "physics_steps"};

std::vector<std::string> trials_header(const SweepSpec& spec,
                                       const std::vector<std::string>& metrics) {
  std::vector<std::string> h = {"index", "cell", "replicate", "seed"};
  for (const auto& a : spec.axes) h.push_back(a.name());
  h.push_back("status");
  h.insert(h.end(), metrics.begin(), metrics.end());
  return h;
}

std::string trials_row(const TrialPlan& plan, const TrialOutcome& outcome) {
  std::vector<std::string> f = {std::to_string(plan.index), std::to_string(plan.cell),
                                std::to_string(plan.replicate), std::to_string(plan.seed)};
  for (const auto& v : plan.axis_values) f.push_back(v.dump());
  f.push_back(outcome.status);
  for (const double m : outcome.metrics) f.push_back(number_text_or_empty(m));
  return trace::join_csv_line(f);
}

std::string timings_row(long index, double wall_s, const TrialOutcome& outcome) {
  return trace::join_csv_line({std::to_string(index), number_text_or_empty(wall_s),
                               number_text_or_empty(outcome.sim_time_s),
                               std::to_string(outcome.physics_steps)});
}

// Rewrites path with header and rows sorted by their first field (the trial index).
void write_sorted(const std::string& path, const std::vector<std::string>& header,
                  std::vector<std::vector<std::string>> rows) {
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) {
    return std::stol(a.front()) < std::stol(b.front());
  });
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    out << trace::join_csv_line(header) << '\n';
    for (const auto& r : rows) out << trace::join_csv_line(r) << '\n';
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

// Appends rows to a CSV file that already holds its header.
class Appender {
 public:
  explicit Appender(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "a")) {
    if (file_ == nullptr) throw std::runtime_error("cannot append to " + path);
  }
  ~Appender() { std::fclose(file_); }
  Appender(const Appender&) = delete;
  Appender& operator=(const Appender&) = delete;
  void write(const std::string& row) {
    const std::string line = row + '\n';
    if (std::fwrite(line.data(), 1, line.size(), file_) != line.size() || std::fflush(file_) != 0)
      throw std::runtime_error("cannot write " + path_);
  }

 private:
  std::string path_;
  std::FILE* file_;
};

// The trial index in a row's first field: a whole number in [0, trial_count), or an error
// naming the file and the row.
long row_index(const std::string& path, std::size_t row, const std::string& field,
               long trial_count) {
  long index = -1;
  const char* end = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(field.data(), end, index);
  if (ec != std::errc() || ptr != end || index < 0 || index >= trial_count)
    throw ConfigError(path + " row " + std::to_string(row + 1) + ": trial index '" + field +
                      "' is not a trial of this sweep (0-" + std::to_string(trial_count - 1) +
                      "); the file was edited or belongs to another run");
  return index;
}

std::vector<std::string> timings_header() {
  return {std::begin(kTimingsHeader), std::end(kTimingsHeader)};
}

nlohmann::json read_json(const std::string& path) {
  return config::read_json_file(path);
}

}  // namespace

namespace {

// The run folder of a sweep shard and the names its files are checked by.
struct SweepFolder {
  std::string dir;
  std::string hash;   // the config's
  std::string shard;  // "K/N"
  std::string trials_path;
  std::string timings_path;
  std::vector<std::string> header;  // trials.csv's
};

// Resumes a run folder: checks it is this config's shard, keeps its complete rows (a row torn by
// a kill is dropped and its trial runs again; a row that appears twice is kept once; two
// different rows for one trial are an error) and returns the trials they hold.
std::set<long> resume_folder(const SweepFolder& f, const SweepSpec& spec,
                             const SweepOptions& options,
                             std::optional<RunFolderLock>& folder_lock) {
  const std::string& dir = f.dir;
  if (!options.resume)
    throw ConfigError("run folder " + dir + " already holds a run; use --resume or another --out");
  const auto manifest = read_json(dir + "/manifest.json");
  if (manifest.value("config_hash", "") != f.hash)
    throw ConfigError("run folder " + dir + " belongs to another config (hash " +
                      manifest.value("config_hash", "?") + ", this config " + f.hash + ")");
  if (manifest.value("shard", "1/1") != f.shard)
    throw ConfigError("run folder " + dir + " holds shard " + manifest.value("shard", "?") +
                      ", not " + f.shard);
  folder_lock.emplace(dir);
  std::set<long> done;
  auto trials = trace::read_csv(f.trials_path);
  if (trials.header != f.header) throw ConfigError(f.trials_path + " has another header");
  std::map<long, std::vector<std::string>> by_index;
  for (std::size_t i = 0; i < trials.rows.size(); ++i) {
    auto& r = trials.rows[i];
    const long index = row_index(f.trials_path, i, r.front(), spec.trial_count());
    const auto [it, fresh] = by_index.emplace(index, r);
    if (!fresh && it->second != r)
      throw ConfigError(f.trials_path + ": two different rows for trial " + std::to_string(index) +
                        "; remove the wrong one or start afresh");
  }
  std::vector<std::vector<std::string>> trial_rows;
  for (auto& [index, r] : by_index) {
    done.insert(index);
    trial_rows.push_back(std::move(r));
  }
  std::map<long, std::vector<std::string>> timing_by_index;
  if (fs::exists(f.timings_path)) {
    const auto timings = trace::read_csv(f.timings_path);
    for (std::size_t i = 0; i < timings.rows.size(); ++i) {
      const long index = row_index(f.timings_path, i, timings.rows[i].front(), spec.trial_count());
      if (done.count(index) != 0) timing_by_index.emplace(index, timings.rows[i]);
    }
  }
  std::vector<std::vector<std::string>> timing_rows;
  for (auto& [index, r] : timing_by_index) timing_rows.push_back(std::move(r));
  write_sorted(f.trials_path, f.header, std::move(trial_rows));
  write_sorted(f.timings_path, timings_header(), std::move(timing_rows));
  return done;
}

// A new run folder, built aside and renamed into place, so a kill at any moment leaves either
// no run folder or one that --resume accepts.
void create_folder(const SweepFolder& f, const nlohmann::json& config,
                   std::optional<RunFolderLock>& folder_lock) {
  const std::string& dir = f.dir;
  if (fs::exists(dir) && !fs::is_empty(dir))
    throw ConfigError("run folder " + dir + " exists and is not a run; choose another --out");
  fs::path target = fs::path(dir).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();  // "out/" names "out"
  const std::string partial = target.string() + ".partial";
  // Locked before it is cleared: a second process starting the same --out waits for nothing
  // and fails; the lock moves with the folder when it is renamed into place.
  fs::create_directories(partial);
  folder_lock.emplace(partial);
  for (const auto& entry : fs::directory_iterator(partial))
    if (entry.path().filename() != ".lock") fs::remove_all(entry.path());
  write_json_atomic(partial + "/config.json", config);
  write_sorted(partial + "/trials.csv", f.header, {});
  write_sorted(partial + "/timings.csv", timings_header(), {});
  write_json_atomic(partial + "/manifest.json", {{"schema_version", kResultSchemaVersion},
                                                 {"kind", "sweep"},
                                                 {"config_hash", f.hash},
                                                 {"shard", f.shard},
                                                 {"completed", false}});
  if (fs::exists(target)) fs::remove(target);  // empty, checked above
  fs::rename(partial, target);
}

// Runs the pending trials on `threads` threads, each row written as its trial ends (timing
// first: a kill between the two leaves a timing without a trial, which resume drops); returns
// how many finished (fewer when options.stop was raised). Rethrows a trial's failure.
long run_pending(const SweepFolder& f, const SweepSpec& spec, const std::vector<long>& pending,
                 std::size_t metric_count, const TrialFunction& trial, const SweepOptions& options,
                 int threads, Clock::time_point start) {
  Appender trials_out(f.trials_path);
  Appender timings_out(f.timings_path);
  std::mutex mutex;
  std::exception_ptr failure;
  long finished = 0;
  const bool show = options.progress && isatty(STDERR_FILENO) != 0;
  const std::set<long> traced(spec.trace_trials.begin(), spec.trace_trials.end());

#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t i = 0; i < pending.size(); ++i) {
    {
      const std::lock_guard<std::mutex> lock(mutex);
      if (failure) continue;
    }
    if (options.stop != nullptr && options.stop->load()) continue;  // no new trial
    try {
      const TrialPlan plan = plan_trial(spec, pending[i]);
      std::string trace_path;
      if (traced.count(plan.index) != 0) {
        std::string name = options.trace_file;
        const auto at = name.find("{index}");
        if (at != std::string::npos) name.replace(at, 7, std::to_string(plan.index));
        trace_path = f.dir + "/" + name;
      }
      const auto t0 = Clock::now();
      TrialOutcome outcome = trial(plan, trace_path);
      const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
      if (outcome.metrics.size() != metric_count)
        throw std::logic_error("trial returned " + std::to_string(outcome.metrics.size()) +
                               " metrics, expected " + std::to_string(metric_count));
      const std::lock_guard<std::mutex> lock(mutex);
      timings_out.write(timings_row(plan.index, wall, outcome));
      trials_out.write(trials_row(plan, outcome));
      ++finished;
      if (show) {
        const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
        const double rate = static_cast<double>(finished) / elapsed;
        std::fprintf(
            stderr, "\r%ld/%zu trials, %.2f trials/s, ETA %.0f s   ", finished, pending.size(),
            rate, static_cast<double>(pending.size() - static_cast<std::size_t>(finished)) / rate);
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex);
      if (!failure) failure = std::current_exception();
    }
  }
  if (show) std::fprintf(stderr, "\n");
  if (failure) std::rethrow_exception(failure);
  return finished;
}

}  // namespace

SweepReport run_sweep(const nlohmann::json& config, const SweepSpec& spec,
                      const std::vector<std::string>& metric_names, const TrialFunction& trial,
                      const SweepOptions& options) {
  if (options.shard_count < 1 || options.shard_index < 1 ||
      options.shard_index > options.shard_count)
    throw ConfigError("--shard K/N needs 1 <= K <= N");
  SweepFolder f;
  f.dir = options.out_dir;
  f.hash = config_hash(config);
  f.shard = std::to_string(options.shard_index) + "/" + std::to_string(options.shard_count);
  f.trials_path = f.dir + "/trials.csv";
  f.timings_path = f.dir + "/timings.csv";
  f.header = trials_header(spec, metric_names);
  const std::string& dir = f.dir;

  std::set<long> done;
  std::optional<RunFolderLock> folder_lock;  // held until the run ends
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw ConfigError("--out " + dir + " is a file, not a run folder");
  if (fs::exists(dir + "/manifest.json")) {
    done = resume_folder(f, spec, options, folder_lock);
  } else {
    create_folder(f, config, folder_lock);
  }

  std::vector<long> pending;
  long shard_trials = 0;
  for (long k = 0; k < spec.trial_count(); ++k) {
    if (shard_of(k, options.shard_count) != options.shard_index) continue;
    ++shard_trials;
    if (done.count(k) == 0) pending.push_back(k);
  }
  const int threads = options.threads > 0 ? options.threads : omp_get_max_threads();
  nlohmann::json manifest = {{"schema_version", kResultSchemaVersion},
                             {"kind", "sweep"},
                             {"config_hash", f.hash},
                             {"program_version", build_info().version},
                             {"build_type", build_info().build_type},
                             {"compiler", build_info().compiler},
                             {"master_seed", spec.master_seed},
                             {"trial_count", spec.trial_count()},
                             {"shard", f.shard},
                             {"shard_trials", shard_trials},
                             {"threads", threads},
                             {"completed", false}};
  write_json_atomic(dir + "/manifest.json", manifest);

  const auto start = Clock::now();
  const long finished =
      run_pending(f, spec, pending, metric_names.size(), trial, options, threads, start);

  SweepReport report;
  report.shard_trials = shard_trials;
  report.ran = static_cast<long>(pending.size());
  report.resumed = static_cast<long>(done.size());
  report.threads = threads;
  report.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  report.trials_per_s = report.wall_s > 0.0 ? static_cast<double>(report.ran) / report.wall_s : 0.0;
  if (finished < static_cast<long>(pending.size())) {
    // stopped: every finished trial is on disk; the folder stays incomplete, for --resume
    report.stopped = true;
    report.ran = finished;
    report.trials_per_s = report.wall_s > 0.0 ? static_cast<double>(finished) / report.wall_s : 0.0;
    return report;
  }

  // Complete: sort the files by index and write the summary.
  write_sorted(f.trials_path, f.header, trace::read_csv(f.trials_path).rows);
  write_sorted(f.timings_path, timings_header(), trace::read_csv(f.timings_path).rows);
  write_json_atomic(dir + "/summary.json", summarize_folder(dir));
  manifest["completed"] = true;
  manifest["wall_time_s"] = report.wall_s;
  manifest["trials_per_s"] = report.trials_per_s;
  manifest["trials_run"] = report.ran;
  manifest["trials_resumed"] = report.resumed;
  write_json_atomic(dir + "/manifest.json", manifest);
  return report;
}

nlohmann::json summarize_folder(const std::string& dir) {
  const auto table = trace::read_csv(dir + "/trials.csv");
  const std::size_t status_col = table.column("status");
  const std::size_t cell_col = table.column("cell");
  std::map<long, std::vector<const std::vector<std::string>*>> cells;
  for (const auto& r : table.rows) cells[std::stol(r[cell_col])].push_back(&r);
  nlohmann::json out = {{"schema_version", kResultSchemaVersion},
                        {"cells", nlohmann::json::array()}};
  for (const auto& [cell, rows] : cells) {
    nlohmann::json c = {{"cell", cell}, {"count", rows.size()}};
    nlohmann::json axes = nlohmann::json::object();
    for (std::size_t col = 4; col < status_col; ++col) {
      // Grid axes hold one value per cell; sampled axes vary, and are summarized as metrics.
      std::set<std::string> distinct;
      for (const auto* r : rows) distinct.insert((*r)[col]);
      if (distinct.size() == 1) axes[table.header[col]] = nlohmann::json::parse(*distinct.begin());
    }
    c["axes"] = axes;
    long ok = 0;
    for (const auto* r : rows) ok += (*r)[status_col] == "ok" ? 1 : 0;
    c["ok_rate"] = static_cast<double>(ok) / static_cast<double>(rows.size());
    nlohmann::json metrics = nlohmann::json::object();
    for (std::size_t col = status_col + 1; col < table.header.size(); ++col) {
      std::vector<double> values;
      for (const auto* r : rows)
        values.push_back((*r)[col].empty() ? std::nan("") : std::stod((*r)[col]));
      const Summary s = summarize(values);
      const auto num = [](double v) {
        return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
      };
      metrics[table.header[col]] = {{"count", s.count},
                                    {"mean", num(s.mean)},
                                    {"std", num(s.std)},
                                    {"median", num(s.median)},
                                    {"p95", num(s.p95)},
                                    {"min", num(s.min)},
                                    {"max", num(s.max)},
                                    {"ci95_low", num(s.ci95_low)},
                                    {"ci95_high", num(s.ci95_high)}};
    }
    c["metrics"] = metrics;
    if (metrics.contains("balanced")) c["balanced_rate"] = metrics["balanced"]["mean"];
    // Calibration of the reported CoM std, over the trials that report one: the share whose
    // error lies within two reported sigma (95 % for a calibrated Gaussian), and the rms error
    // (bias included) over the rms reported std (1 when calibrated).
    for (const char* axis : {"x", "y", "z"}) {
      const auto z = table.find_column(std::string("com_z_score_") + axis);
      const auto e = table.find_column(std::string("com_error_") + axis + "_m");
      const auto sd = table.find_column(std::string("com_std_") + axis + "_m");
      if (!z || !e || !sd) continue;
      const std::size_t z_col = *z, e_col = *e, s_col = *sd;
      long with_std = 0;
      long within = 0;
      double error_ss = 0.0;
      double std_ss = 0.0;
      for (const auto* r : rows) {
        if ((*r)[z_col].empty()) continue;
        ++with_std;
        within += std::abs(std::stod((*r)[z_col])) <= 2.0 ? 1 : 0;
        error_ss += std::pow(std::stod((*r)[e_col]), 2);
        std_ss += std::pow(std::stod((*r)[s_col]), 2);
      }
      const bool any = with_std > 0 && std_ss > 0.0;
      c[std::string("within_2sigma_") + axis] =
          any ? nlohmann::json(static_cast<double>(within) / static_cast<double>(with_std))
              : nlohmann::json(nullptr);
      c[std::string("com_rms_error_over_std_") + axis] =
          any ? nlohmann::json(std::sqrt(error_ss / std_ss)) : nlohmann::json(nullptr);
    }
    out["cells"].push_back(c);
  }
  return out;
}

void merge_sweeps(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throw ConfigError("merge: no shard folders given");
  std::string hash;
  nlohmann::json manifest;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<std::vector<std::string>> timing_rows;
  std::set<long> seen;
  long trial_count = -1;
  for (const auto& d : shard_dirs) {
    const auto m = read_json(d + "/manifest.json");
    if (!m.value("completed", false)) throw ConfigError("merge: " + d + " is not a completed run");
    if (hash.empty()) {
      hash = m.at("config_hash").get<std::string>();
      manifest = m;
      trial_count = m.at("trial_count").get<long>();
    } else if (m.at("config_hash").get<std::string>() != hash) {
      throw ConfigError("merge: " + d + " comes from another config than " + shard_dirs.front());
    }
    auto t = trace::read_csv(d + "/trials.csv");
    if (header.empty()) header = t.header;
    if (t.header != header) throw ConfigError("merge: " + d + "/trials.csv has another header");
    for (auto& r : t.rows) {
      if (!seen.insert(std::stol(r.front())).second)
        throw ConfigError("merge: trial " + r.front() + " appears twice (in " + d + ")");
      rows.push_back(std::move(r));
    }
    for (auto& r : trace::read_csv(d + "/timings.csv").rows) timing_rows.push_back(std::move(r));
  }
  if (static_cast<long>(seen.size()) != trial_count)
    throw ConfigError("merge: the shards hold " + std::to_string(seen.size()) + " of " +
                      std::to_string(trial_count) + " trials");
  if (fs::exists(out_dir) && !fs::is_empty(out_dir))
    throw ConfigError("merge: output folder " + out_dir + " exists and is not empty");
  fs::create_directories(out_dir);
  fs::copy_file(shard_dirs.front() + "/config.json", out_dir + "/config.json");
  write_sorted(out_dir + "/trials.csv", header, std::move(rows));
  write_sorted(out_dir + "/timings.csv", timings_header(), std::move(timing_rows));
  for (const auto& d : shard_dirs)
    for (const auto& entry : fs::directory_iterator(d))
      if (entry.path().filename().string().rfind("trace", 0) == 0)
        fs::copy_file(entry.path(), out_dir + "/" + entry.path().filename().string());
  write_json_atomic(out_dir + "/summary.json", summarize_folder(out_dir));
  manifest["shard"] = "1/1";
  manifest["shard_trials"] = trial_count;
  manifest["merged_from"] = shard_dirs;
  manifest.erase("wall_time_s");
  manifest.erase("trials_per_s");
  write_json_atomic(out_dir + "/manifest.json", manifest);
}

}  // namespace wabench::harness
