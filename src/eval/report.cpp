// The benchmark's Markdown tables.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "tograsp/core/error.hpp"
#include "tograsp/eval/execution.hpp"

namespace tograsp::eval {

using core::InputError;
using Eigen::Vector3d;

std::pair<double, double> wilson(int k, int n) {
  if (n == 0) return {0, 1};
  const double z = 1.96, p = static_cast<double>(k) / n;
  const double d = 1 + z * z / n, c = (p + z * z / (2 * n)) / d;
  const double h = z * std::sqrt(p * (1 - p) / n + z * z / (4.0 * n * n)) / d;
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

namespace {

using Key = std::vector<std::string>;

// The sources of `trials` in their order ("procedural", then "ycb", ...).
std::vector<std::string> sources_of(const std::vector<Trial>& trials) {
  std::vector<std::string> sources;
  for (const auto& t : trials)
    if (std::find(sources.begin(), sources.end(), t.source) == sources.end())
      sources.push_back(t.source);
  return sources;
}

// row(source, which, method, sum) for each summary of `sums` (keyed source, "headline" or
// "all", method), in the tables' order.
template <class Sum, class Fn>
void each_summary(const std::vector<std::string>& sources, const std::vector<std::string>& methods,
                  const std::map<Key, Sum>& sums, const Fn& row) {
  for (const auto& source : sources)
    for (const auto& which : {std::string("headline"), std::string("all")})
      for (const auto& m : methods) {
        const auto it = sums.find({source, which, m});
        if (it != sums.end()) row(source, which, m, it->second);
      }
}

// The robust tables: each trial a view's share of successes under the error model, averaged
// over views, with a normal 95 % interval over the views (their draws are not independent
// trials of one grasp, so the views, not the executions, are the samples).
std::string robust_markdown(const std::vector<Trial>& trials,
                            const std::vector<std::string>& methods) {
  struct Mean {
    int n = 0, chosen = 0;
    double sum = 0, sq = 0, held_chosen = 0, success_chosen = 0;
    double mean() const { return n ? sum / n : 0; }
    std::pair<double, double> interval() const {
      if (n < 2) return {0, 1};
      const double m = mean(), sd = std::sqrt(std::max(0.0, (sq - n * m * m) / (n - 1)));
      const double h = 1.96 * sd / std::sqrt(static_cast<double>(n));
      return {std::max(0.0, m - h), std::min(1.0, m + h)};
    }
  };
  int draws = 0;
  std::map<Key, Mean> rows;  // source, category, task, method
  for (const auto& t : trials) {
    if (t.robust_trials == 0) continue;
    draws = t.robust_trials;
    const double rate = static_cast<double>(t.robust_success) / t.robust_trials;
    auto& r = rows[{t.source, t.category, t.task, t.method}];
    ++r.n, r.sum += rate, r.sq += rate * rate;
    if (t.selected && t.method != "oracle") {
      ++r.chosen;
      r.held_chosen += static_cast<double>(t.robust_held) / t.robust_trials;
      r.success_chosen += rate;
    }
  }
  if (rows.empty()) return "";
  const auto pct = [](double v) { return fmt::format("{:.0f} %", 100 * v); };
  const auto headline = [&](const Key& k) {
    const auto o = rows.find({k[0], k[1], k[2], "oracle"});
    return o != rows.end() && o->second.mean() >= kFeasibleOracle;
  };
  std::string md = fmt::format(
      "\n## Robust execution\n\nEach chosen grasp executed {} times off the chosen pose by "
      "draws of the error model (the same draws for every method of a view); a view's figure is "
      "its share of successes, averaged over the views. The robust oracle picks the view's best "
      "candidate on those draws and is scored on {} fresh ones.\n\n"
      "| objects | category | task | views | robust headline |",
      draws, draws);
  for (const auto& m : methods) md += " " + m + " |";
  md += "\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) md += "---|";
  md += "\n";
  std::map<Key, int> tasks;
  for (const auto& [k, r] : rows) tasks[{k[0], k[1], k[2]}] = r.n;
  for (const auto& [k, n] : tasks) {
    md +=
        fmt::format("| {} | {} | {} | {} | {} |", k[0], k[1], k[2], n, headline(k) ? "yes" : "no");
    for (const auto& m : methods) {
      const auto it = rows.find({k[0], k[1], k[2], m});
      md += " " + (it == rows.end() ? std::string("–") : pct(it->second.mean())) + " |";
    }
    md += "\n";
  }
  md += fmt::format(
      "\nRobust headline: the tasks where the robust oracle succeeds in at least {:.0f} % of "
      "its executions. Held and success when chosen: over the views where the method chose a "
      "grasp.\n\n"
      "| objects | tasks | method | views | success | 95 % interval | of the robust oracle's | "
      "held when chosen | success when chosen |\n|---|---|---|---|---|---|---|---|---|\n",
      100 * kFeasibleOracle);
  std::map<Key, Mean> sums;  // source, "headline" or "all", method
  for (const auto& [k, r] : rows) {
    for (const auto& which : {std::string("all"), std::string("headline")}) {
      if (which == "headline" && !headline(k)) continue;
      auto& a = sums[{k[0], which, k[3]}];
      a.n += r.n, a.sum += r.sum, a.sq += r.sq, a.chosen += r.chosen;
      a.held_chosen += r.held_chosen, a.success_chosen += r.success_chosen;
    }
  }
  each_summary(sources_of(trials), methods, sums,
               [&](const std::string& source, const std::string& which, const std::string& m,
                   const Mean& r) {
                 const auto [lo, hi] = r.interval();
                 const auto o = sums.find({source, which, "oracle"});
                 const double best = o == sums.end() ? 0 : o->second.mean();
                 const bool chosen = m != "oracle" && r.chosen;
                 md += fmt::format("| {} | {} | {} | {} | {} | {:.0f}–{:.0f} % | {} | {} | {} |\n",
                                   source, which, m, r.n, pct(r.mean()), 100 * lo, 100 * hi,
                                   best > 0 ? pct(r.mean() / best) : "–",
                                   chosen ? pct(r.held_chosen / r.chosen) : "–",
                                   chosen ? pct(r.success_chosen / r.chosen) : "–");
               });
  return md;
}

}  // namespace

std::string execution_markdown(const std::vector<Trial>& trials) {
  // The oracle's verdict of each view, where it ran.
  std::map<Key, bool> oracle;
  for (const auto& t : trials)
    if (t.method == "oracle")
      oracle[{t.source, t.object, t.task, std::to_string(t.view)}] = t.held && t.on_task;
  struct Row {
    int n = 0, selected = 0, held = 0, on_task = 0, success = 0, no_good = 0, not_chosen = 0;
  };
  std::map<Key, Row> rows;  // source, category, task, method
  std::vector<std::string> methods;
  for (const auto& m : kMethods)
    for (const auto& t : trials)
      if (t.method == m.name) {
        methods.push_back(m.name);
        break;
      }
  if (methods.empty()) return "No trials.\n";
  for (const auto& t : trials)
    for (const auto& key :
         {Key{t.source, t.category, t.task, t.method}, Key{t.source, "all", "all", t.method}}) {
      auto& r = rows[key];
      const bool success = t.held && t.on_task;
      ++r.n, r.selected += t.selected, r.held += t.held, r.on_task += t.selected && t.on_task;
      r.success += success;
      const auto o = oracle.find({t.source, t.object, t.task, std::to_string(t.view)});
      if (!success && o != oracle.end()) ++(o->second ? r.not_chosen : r.no_good);
    }
  const auto pct = [](int k, int n) { return n ? fmt::format("{:.0f} %", 100.0 * k / n) : "–"; };
  const auto interval = [](int k, int n) {
    const auto [lo, hi] = wilson(k, n);
    return fmt::format("{:.0f}–{:.0f} %", 100 * lo, 100 * hi);
  };
  const auto headline = [&](const Key& k) {
    const auto o = rows.find({k[0], k[1], k[2], "oracle"});
    return o != rows.end() && o->second.success >= kFeasibleOracle * o->second.n;
  };

  std::string md = "Success (held through the shake, fingers on the task's parts) per task:\n\n";
  md += "| objects | category | task | trials | headline |";
  for (const auto& m : methods) md += " " + m + " |";
  md += "\n|---|---|---|---|---|";
  for (std::size_t i = 0; i < methods.size(); ++i) md += "---|";
  md += "\n";
  std::map<Key, Row> per_task;
  for (const auto& [k, r] : rows)
    if (k[3] == methods.front()) per_task[{k[0], k[1], k[2]}] = r;
  for (const auto& [k, r] : per_task) {
    if (k[1] == "all") continue;
    const bool head = headline(k);
    md += fmt::format("| {} | {} | {} | {} | {} |", k[0], k[1], k[2], r.n,
                      oracle.empty() ? "–"
                      : head         ? "yes"
                                     : "no");
    for (const auto& m : methods) {
      const auto& c = rows[{k[0], k[1], k[2], m}];
      md += " " + pct(c.success, c.n) + " |";
    }
    md += "\n";
  }

  if (!oracle.empty()) {
    md += fmt::format(
        "\nHeadline: the tasks where the oracle succeeds in at least {:.0f} % of the trials.\n\n"
        "| objects | tasks | method | trials | success | 95 % interval | of the oracle's |\n"
        "|---|---|---|---|---|---|---|\n",
        100 * kFeasibleOracle);
    std::map<Key, Row> sums;  // source, "headline" or "all", method
    for (const auto& [k, r] : rows) {
      if (k[1] == "all") continue;
      for (const auto& which : {std::string("all"), std::string("headline")}) {
        if (which == "headline" && !headline(k)) continue;
        auto& s = sums[{k[0], which, k[3]}];
        s.n += r.n, s.success += r.success;
      }
    }
    each_summary(sources_of(trials), methods, sums,
                 [&](const std::string& source, const std::string& which, const std::string& m,
                     const Row& r) {
                   const auto o = sums.find({source, which, "oracle"});
                   const int best = o == sums.end() ? 0 : o->second.success;
                   md += fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", source, which, m,
                                     r.n, pct(r.success, r.n), interval(r.success, r.n),
                                     pct(r.success, best));
                 });
  }

  md +=
      "\nPer method; a failure is \"no good candidate\" when the oracle failed on the view too, "
      "else \"not chosen\":\n\n"
      "| objects | category | task | method | trials | grasp chosen | held | fingers on the task's "
      "parts | success | 95 % interval | success when chosen | failed: no good candidate | "
      "failed: not chosen |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [task, first] : per_task)
    for (const auto& m : methods) {
      const Key k = {task[0], task[1], task[2], m};
      if (m == "oracle" || !rows.count(k)) continue;
      const auto& r = rows.at(k);
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                        k[0], k[1], k[2], k[3], r.n, r.selected, r.held, r.on_task,
                        pct(r.success, r.n), interval(r.success, r.n), pct(r.success, r.selected),
                        oracle.empty() ? "–" : std::to_string(r.no_good),
                        oracle.empty() ? "–" : std::to_string(r.not_chosen));
    }
  return md + robust_markdown(trials, methods);
}

}  // namespace tograsp::eval
