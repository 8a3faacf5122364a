#include "aggregation/train/fusion_study.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.h"
#include "perception/line_plot.h"
#include "perception/pr_plot.h"
#include "perception/rate_plot.h"

namespace v2v::aggregation {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kTable1Methods{"nofusion", "output", "lidar", "v2vnet", "v2vnet+codec"};
const std::vector<std::string> kSweepMethods{"output", "lidar", "v2vnet"};
constexpr std::array<int, 3> kCompressionDracoBits{11, 14, 16};

bool IsSweep(const std::string& s) { return s == "delay" || s == "pose-noise" || s == "density"; }

const MethodEval* Find(const FusionEvalResult& r, const std::string& m) {
  for (const auto& me : r.methods)
    if (me.method == m) return &me;
  return nullptr;
}

std::string Cell(const char* fmt, double a, double b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, a, b);
  return buf;
}

std::vector<std::pair<std::string, const perception::ApResult*>> PrCurves(const FusionEvalResult& r) {
  std::vector<std::pair<std::string, const perception::ApResult*>> curves;
  for (const auto& me : r.methods) curves.push_back({me.method + " IoU 0.7", &me.all.ap70});
  return curves;
}

// One evaluation: the table (visibility: by points and speed), PR curves.
Status WriteSingle(const StudyPlan& p, const FusionEvalResult& r, const fs::path& dir, std::string* md) {
  *md = p.study == "visibility" ? VisibilityTable(r)
                                : FusionEvalTable(r) + "\nPaired differences over frames, observed [95 % bootstrap interval]:\n\n" +
                                      PairedDifferencesTable(r);
  V2V_RETURN_IF_ERROR(WriteFileAtomically((dir / (p.study + ".json")).string(), FusionEvalToJson(r, p.runs[0].options) + "\n"));
  return perception::WritePrCurvePng(PrCurves(r), (dir / (p.study + ".png")).string());
}

// The AP@0.7 paired differences of one evaluation (all objects or moving ones only).
std::vector<const perception::PairedDifference*> Ap70Differences(const FusionEvalResult& r, bool moving) {
  std::vector<const perception::PairedDifference*> d;
  for (const auto& x : moving ? r.paired_differences_moving : r.paired_differences)
    if (x.metric == "ap70") d.push_back(&x);
  return d;
}

// One sweep table: per level the objects scored, AP@0.5 / AP@0.7 per method and each fusion
// method's AP@0.7 difference to each baseline with its 95 % interval; `moving`: on moving
// objects only.
Status SweepTable(const StudyPlan& p, const std::vector<FusionEvalResult>& results, bool moving, std::ostringstream& s) {
  const std::vector<std::string>& methods = p.runs[0].options.methods;
  const std::vector<const perception::PairedDifference*> pairs = Ap70Differences(results[0], moving);
  s << "| " << p.x_label << " | objects |";
  for (const auto& m : methods) s << " " << m << " AP@0.5 / 0.7 |";
  for (const auto* d : pairs) s << " " << d->method << " - " << d->baseline << " AP@0.7 [95 %] |";
  s << "\n|---|---|";
  for (size_t i = 0; i < methods.size() + pairs.size(); ++i) s << "---|";
  s << "\n";
  for (size_t i = 0; i < p.runs.size(); ++i) {
    const StudyRun& run = p.runs[i];
    std::ostringstream row;
    int objects = -1;
    for (const std::string& m : methods) {
      const MethodEval* me = Find(results[i], m);
      if (me == nullptr) return InternalError("the " + run.label + " evaluation lacks method " + m);
      const perception::Metrics& x = moving ? me->moving : me->all;
      objects = x.ap50.num_ground_truth;  // the same frames, hence objects, for every method
      row << Cell(" %.1f / %.1f |", 100 * x.ap50.ap, 100 * x.ap70.ap);
    }
    const std::vector<const perception::PairedDifference*> d = Ap70Differences(results[i], moving);
    if (d.size() != pairs.size()) return InternalError("the " + run.label + " evaluation has other method pairs");
    for (size_t k = 0; k < d.size(); ++k)  // each column is the pair its header names
      if (d[k]->method != pairs[k]->method || d[k]->baseline != pairs[k]->baseline)
        return InternalError("the " + run.label + " evaluation pairs " + d[k]->method + " with " + d[k]->baseline + " where the table has " +
                             pairs[k]->method + " - " + pairs[k]->baseline);
    for (const auto* x : d) {
      char buf[64];
      std::snprintf(buf, sizeof buf, " %+.1f [%+.1f, %+.1f] |", x->observed, x->ci95_lo, x->ci95_hi);
      row << buf;
    }
    s << "| " << run.x << " | " << objects << " |" << row.str() << "\n";
  }
  return Status::Ok();
}

// A sweep: the table above per level; the figure plots AP@0.7 against the level. The delay
// study also scores moving objects only (what delay compensation is for): a second table and
// a dashed line per method.
Status WriteSweep(const StudyPlan& p, const std::vector<FusionEvalResult>& results, const fs::path& dir, std::string* md) {
  const std::vector<std::string>& methods = p.runs[0].options.methods;
  const bool with_moving = p.study == "delay";
  nlohmann::json j;
  j["study"] = p.study;
  std::vector<perception::LineSeries> series;
  for (const std::string& m : methods) series.push_back({m, {}, {}});
  for (size_t k = 0; with_moving && k < methods.size(); ++k) {
    series.push_back({methods[k] + " (moving)", {}, {}});
    series.back().dashed = true;
    series.back().color = static_cast<int>(k);
  }
  for (size_t i = 0; i < p.runs.size(); ++i) {
    j["levels"].push_back({{"x", p.runs[i].x}, {"result", nlohmann::json::parse(FusionEvalToJson(results[i], p.runs[i].options))}});
    for (size_t k = 0; k < methods.size(); ++k) {
      const MethodEval* me = Find(results[i], methods[k]);
      if (me == nullptr) return InternalError("the " + p.runs[i].label + " evaluation lacks method " + methods[k]);
      series[k].x.push_back(p.runs[i].x);
      series[k].y.push_back(100 * me->all.ap70.ap);
      if (!with_moving) continue;
      series[methods.size() + k].x.push_back(p.runs[i].x);
      series[methods.size() + k].y.push_back(100 * me->moving.ap70.ap);
    }
  }
  std::ostringstream s;
  s << "All objects:\n\n";
  V2V_RETURN_IF_ERROR(SweepTable(p, results, false, s));
  if (with_moving) {
    char head[96];
    std::snprintf(head, sizeof head, "\nMoving objects only (>= %.0f m/s; the others ignored):\n\n", kMovingMps);
    s << head;
    V2V_RETURN_IF_ERROR(SweepTable(p, results, true, s));
  }
  *md = s.str();
  V2V_RETURN_IF_ERROR(WriteFileAtomically((dir / (p.study + ".json")).string(), j.dump(1) + "\n"));
  const std::string title = "V2V-Sim " + std::string(sim::SplitName(p.runs[0].options.split)) + ": " + p.study;
  return perception::WriteLinePlotPng(series, title, p.x_label, "AP@0.7 (%)", (dir / (p.study + ".png")).string());
}

// Accuracy against bytes per message: Draco at three quantisations for LiDAR Fusion, raw
// float32 and learned-coded features for V2VNet, Output Fusion's detections.
Status WriteCompression(const StudyPlan& p, const std::vector<FusionEvalResult>& results, const fs::path& dir, std::string* md) {
  nlohmann::json j;
  j["study"] = "compression";
  perception::RateSeries lidar{"LiDAR Fusion (Draco)", {}}, v2v{"V2VNet", {}}, out{"Output Fusion", {}};
  std::vector<perception::RateReference> refs;
  std::ostringstream s;
  s << "| method | bytes/message | AP@0.5 | AP@0.7 |\n|---|---|---|---|\n";
  for (size_t i = 0; i < p.runs.size(); ++i) {
    const int bits = p.runs[i].options.draco_bits;
    j["runs"].push_back(nlohmann::json::parse(FusionEvalToJson(results[i], p.runs[i].options)));
    for (const auto& me : results[i].methods) {
      const std::string name = me.method == "lidar" ? "lidar (Draco " + std::to_string(bits) + " bits)" : me.method;
      char buf[160];
      std::snprintf(buf, sizeof buf, "| %s | %.0f | %.1f | %.1f |\n", name.c_str(), me.bytes_per_message, 100 * me.all.ap50.ap,
                    100 * me.all.ap70.ap);
      s << buf;
      const double ap70 = 100 * me.all.ap70.ap;
      if (me.method == "lidar") lidar.points.push_back({me.bytes_per_message, ap70, std::to_string(bits) + " bits"});
      else if (me.method == "v2vnet") v2v.points.push_back({me.bytes_per_message, ap70, "float32"});
      else if (me.method == "v2vnet+codec") v2v.points.push_back({me.bytes_per_message, ap70, "learned codec"});
      else if (me.method == "output") out.points.push_back({me.bytes_per_message, ap70, "detections"});
      else if (me.method == "nofusion") refs.push_back({"No Fusion", ap70});
    }
  }
  *md = s.str();
  V2V_RETURN_IF_ERROR(WriteFileAtomically((dir / "compression.json").string(), j.dump(1) + "\n"));
  return perception::WriteRateAccuracyPng({v2v, lidar, out}, refs, "AP@0.7 (%)", (dir / "compression.png").string());
}

}  // namespace

StatusOr<StudyPlan> PlanStudy(const std::string& study, const FusionEvalOptions& base) {
  StudyPlan p;
  p.study = study;
  auto add = [&](double x, std::vector<std::string> methods, const std::function<void(FusionEvalOptions&)>& apply) {
    StudyRun r;
    char label[64];
    std::snprintf(label, sizeof label, "%s %g", study.c_str(), x);
    r.label = IsSweep(study) || study == "compression" ? label : study;
    r.x = x;
    r.options = base;
    r.options.methods = std::move(methods);
    apply(r.options);
    p.runs.push_back(std::move(r));
  };
  if (study == "table1" || study == "visibility") {
    add(0, kTable1Methods, [](FusionEvalOptions&) {});
  } else if (study == "mixed") {
    add(0, {"nofusion", "output", "lidar", "v2vnet+codec", "mixed"}, [](FusionEvalOptions&) {});
  } else if (study == "delay") {
    p.x_label = "max delay t (s), delays U(0, t)";
    for (double t : {0.0, 0.025, 0.05, 0.075, 0.1}) add(t, kSweepMethods, [t](FusionEvalOptions& o) { o.delay_max_s = t; });
  } else if (study == "pose-noise") {
    p.x_label = "position sigma (m); heading sigma = 10 x that in degrees";
    for (int k = 0; k <= 4; ++k)
      add(0.1 * k, kSweepMethods, [k](FusionEvalOptions& o) {
        o.pose_sigma_m = 0.1 * k;
        o.heading_sigma_deg = 1.0 * k;
      });
  } else if (study == "density") {
    p.x_label = "share of candidate vehicles that are SDVs";
    for (double s : {0.0, 0.25, 0.5, 0.75, 1.0})
      add(s, {"nofusion", "output", "lidar", "v2vnet"}, [s](FusionEvalOptions& o) { o.sdv_share = s; });
  } else if (study == "compression") {
    p.x_label = "Draco position bits";
    // Every method once (at the first quantisation), then LiDAR Fusion at the others.
    for (int bits : kCompressionDracoBits)
      add(bits, bits == kCompressionDracoBits[0] ? kTable1Methods : std::vector<std::string>{"lidar"},
          [bits](FusionEvalOptions& o) { o.draco_bits = bits; });
  } else {
    return InvalidArgumentError("unknown study '" + study + "' (table1, delay, pose-noise, density, compression, visibility, mixed)");
  }
  return p;
}

StatusOr<std::string> RunStudy(const StudyPlan& plan, const StudyEvaluator& evaluate, const std::string& dir) {
  if (plan.runs.empty()) return InvalidArgumentError("study " + plan.study + " has no evaluations");
  std::vector<FusionEvalResult> results;
  for (const StudyRun& run : plan.runs) {
    auto r = evaluate(run);
    if (!r.ok()) return r.status();
    results.push_back(*std::move(r));
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return IoError("cannot create " + dir + ": " + ec.message());
  std::string md;
  if (plan.study == "compression") {
    V2V_RETURN_IF_ERROR(WriteCompression(plan, results, dir, &md));
  } else if (IsSweep(plan.study)) {
    V2V_RETURN_IF_ERROR(WriteSweep(plan, results, dir, &md));
  } else {
    V2V_RETURN_IF_ERROR(WriteSingle(plan, results[0], dir, &md));
  }
  V2V_RETURN_IF_ERROR(WriteFileAtomically((fs::path(dir) / (plan.study + ".md")).string(), md));
  return md;
}

std::string VisibilityTable(const FusionEvalResult& r) {
  std::ostringstream s;
  s << "| method |";
  for (const char* b : kPointBuckets) s << " AP@0.5 " << b << " pts |";
  for (const char* b : kSpeedBuckets) s << " AP@0.5 " << b << " |";
  s << "\n|---|";
  for (size_t i = 0; i < kPointBuckets.size() + kSpeedBuckets.size(); ++i) s << "---|";
  s << "\n";
  auto cell = [&](const perception::Metrics& m) {
    char buf[64];
    std::snprintf(buf, sizeof buf, " %.1f (%d) |", 100 * m.ap50.ap, m.ap50.num_ground_truth);
    s << buf;
  };
  for (const auto& me : r.methods) {
    s << "| " << me.method << " |";
    for (const auto& m : me.by_points) cell(m);
    for (const auto& m : me.by_speed) cell(m);
    s << "\n";
  }
  return s.str();
}

StatusOr<std::string> ReportFusionEval(const FusionEvalResult& r, const FusionEvalOptions& o, const EvalOutputs& out) {
  if (!out.json.empty()) V2V_RETURN_IF_ERROR(WriteFileAtomically(out.json, FusionEvalToJson(r, o) + "\n"));
  std::vector<std::pair<std::string, const perception::ApResult*>> curves;
  std::vector<std::pair<std::string, const std::vector<perception::EvalFrame>*>> dumped;
  for (const MethodEval& me : r.methods) {
    curves.push_back({me.method + " IoU 0.7", &me.all.ap70});
    dumped.push_back({me.method, &me.frames});
  }
  if (!out.plot.empty()) V2V_RETURN_IF_ERROR(perception::WritePrCurvePng(curves, out.plot));
  if (!out.dump_dir.empty()) V2V_RETURN_IF_ERROR(perception::WriteScoringDump(out.dump_dir, dumped));
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "%d frames, %.2f senders per receiver on average:\n", r.frames, r.mean_senders);
  s << line << FusionEvalTable(r)
    << "\nAP@0.5 by LiDAR points on the object (receiver's own sweep) and by speed (objects):\n" << VisibilityTable(r);
  if (!r.paired_differences.empty())
    s << "\nPaired differences over frames, observed [95 % bootstrap interval, " << o.bootstrap_resamples << " resamples]:\n"
      << PairedDifferencesTable(r);
  if (!r.paired_differences_moving.empty())
    s << "\nThe same on moving objects only (>= " << kMovingMps << " m/s):\n" << PairedDifferencesTable(r, true);
  for (const MethodEval& me : r.methods) {
    std::snprintf(line, sizeof line, "%s: %.1f ms per frame at the receiver (%d threads)\n", me.method.c_str(), me.ms_receiver, o.threads);
    s << line;
  }
  if (!out.dump_dir.empty()) {
    s << "wrote " << out.dump_dir << "/gt.json and";
    for (size_t k = 0; k < dumped.size(); ++k) s << (k == 0 ? " " : ", ") << dumped[k].first << "_det.json";
    s << " (score with v2v score --gt --det)\n";
  }
  return s.str();
}

StatusOr<std::string> EvaluateOrStudy(const std::string& study, const FusionEvalOptions& o, const EvalOutputs& out,
                                      const std::string& study_dir, const LabelledEvaluator& evaluate,
                                      const std::function<void(const std::string&)>& print) {
  if (study.empty()) {
    V2V_ASSIGN_OR_RETURN(const FusionEvalResult r, evaluate(o, "eval"));
    return ReportFusionEval(r, o, out);
  }
  V2V_ASSIGN_OR_RETURN(const StudyPlan plan, PlanStudy(study, o));
  const bool single = plan.runs.size() == 1;
  if (!single && (!out.json.empty() || !out.plot.empty() || !out.dump_dir.empty()))
    return InvalidArgumentError("--out, --plot and --dump-scoring are for one evaluation; the " + study + " study writes " + study_dir +
                                "/" + study + ".{json,md,png}");
  V2V_ASSIGN_OR_RETURN(const std::string md, RunStudy(plan, [&](const StudyRun& run) -> StatusOr<FusionEvalResult> {
    V2V_ASSIGN_OR_RETURN(FusionEvalResult r, evaluate(run.options, run.label));
    if (single) {
      V2V_ASSIGN_OR_RETURN(const std::string report, ReportFusionEval(r, run.options, out));
      print(report);
    } else {
      print(run.label + ":\n" + FusionEvalTable(r));
    }
    return r;
  }, study_dir));
  return md + "\nwrote " + study_dir + "/" + study + ".{json,md,png}\n";
}

}  // namespace v2v::aggregation
