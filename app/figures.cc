#include "brakelab/app/figures.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <sstream>
#include <string_view>

#include "brakelab/app/output.h"
#include "brakelab/vehicle/car_def.h"

namespace brakelab {
namespace {

struct Series {
  const char* label;
  std::function<double(const TraceRow&, double radius)> value;
  bool first_run_only = false;  // e.g. the slip reference, the same for every run
};

struct Figure {
  const char* name;
  const char* title;
  const char* ylabel;
  std::vector<Series> series;      // plotted for every run
  bool model_runs_only = false;    // Fig. 4: only runs whose controller has an observer
  bool zoom_on_reference = false;  // Fig. 3: a second panel at ±30 % around the reference
  bool robust_range = false;       // y range from the 1st–99th percentile (a finite-difference
                                   // signal has spikes where the slip definition changes slope)
};

std::vector<Figure> PaperFigures() {
  return {
      {"fig2_speeds",
       "Fig. 2: vehicle and wheel angular speed",
       "angular speed [rad/s]",
       {{"vehicle v/R", [](const TraceRow& r, double rad) { return r.v_mps / rad; }},
        {"wheel ω", [](const TraceRow& r, double) { return r.omega_radps; }}}},
      {"fig3_slip",
       "Fig. 3: wheel slip and its reference",
       "slip λ [-]",
       {{"slip λ", [](const TraceRow& r, double) { return r.slip; }},
        {"reference λd", [](const TraceRow& r, double) { return r.slip_ref; }, true}},
       false,
       true},
      {"fig4_uncertainty",
       "Fig. 4: lumped uncertainty, actual and estimated",
       "D [1/s²]",
       {{"actual D", [](const TraceRow& r, double) { return r.d_actual; }},
        {"estimate D̂", [](const TraceRow& r, double) { return r.d_hat; }}},
       true,
       false,
       true},
      {"fig5_torque",
       "Fig. 5: brake torque",
       "brake torque [N·m]",
       {{"Tb", [](const TraceRow& r, double) { return r.brake_torque_nm; }}}},
      {"fig6_distance",
       "Fig. 6: distance travelled",
       "distance [m]",
       {{"x", [](const TraceRow& r, double) { return r.x_m; }}}},
  };
}

std::string GnuplotQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// A figure of one or more panels, each a set of (x, y) series, for the figures that are not the
// paper's (the car's and the estimates'): any column of any run against any other.
struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
  int color = 1;  // gnuplot line colour index; 0: black
  int dash = 1;
};
struct PlotPanel {
  std::string title, xlabel = "time [s]", ylabel;
  std::vector<PlotSeries> series;
  std::string yrange;  // gnuplot "[lo:hi]", or "" for autoscale
};
struct PlotFigure {
  std::string name, title;
  std::vector<PlotPanel> panels;
  int columns = 1;  // multiplot layout: panels in rows of this many
};

// FIG.dat (one block per series, in panel order) and FIG.gp.
void WritePlotFigure(const std::filesystem::path& dir, const PlotFigure& fig) {
  std::vector<const PlotPanel*> shown;  // a panel without series has no plot to draw
  for (const PlotPanel& p : fig.panels) {
    if (!p.series.empty()) shown.push_back(&p);
  }
  std::ostringstream dat;
  dat << "# " << fig.title << "\n";
  int block = 0;
  for (const PlotPanel* panel : shown) {
    const PlotPanel& p = *panel;
    for (const PlotSeries& s : p.series) {
      dat << "# block " << block++ << ": " << p.title << ": " << s.label << "\n";
      for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        dat << FormatDouble(s.x[i]) << "\t" << FormatDouble(s.y[i]) << "\n";
      }
      dat << "\n\n";
    }
  }
  WriteFileAtomic(dir / (fig.name + ".dat"), dat.str());

  const int cols = std::max(fig.columns, 1);
  const int rows = static_cast<int>((shown.size() + cols - 1) / cols);
  std::ostringstream gp;
  gp << "# " << fig.title << ". Re-run inside this folder: gnuplot " << fig.name << ".gp\n"
     << "set terminal pngcairo size " << (cols > 1 ? 1400 : 1100) << "," << 160 + 460 * rows
     << " noenhanced font 'DejaVu Sans,11'\n"
     << "set output '" << fig.name << ".png'\n"
     << "set grid\nset key outside right top\nset datafile missing 'nan'\n";
  const bool multi = shown.size() > 1;
  if (multi) {
    gp << "set multiplot layout " << rows << "," << cols << " title " << GnuplotQuote(fig.title)
       << "\n";
  }
  block = 0;
  for (const PlotPanel* panel : shown) {
    const PlotPanel& p = *panel;
    gp << "set title " << GnuplotQuote(multi ? p.title : fig.title + " - " + p.title) << "\n"
       << "set xlabel " << GnuplotQuote(p.xlabel) << "\nset ylabel " << GnuplotQuote(p.ylabel)
       << "\n"
       << (p.yrange.empty() ? "set autoscale y" : "set yrange " + p.yrange) << "\n";
    gp << "plot \\\n";
    for (size_t k = 0; k < p.series.size(); ++k) {
      const PlotSeries& s = p.series[k];
      gp << "  '" << fig.name << ".dat' index " << block++ << " using 1:2 with lines lw 1.5 lc "
         << (s.color == 0 ? std::string("rgb 'black'") : std::to_string(s.color)) << " dt "
         << s.dash << " title " << GnuplotQuote(s.label) << (k + 1 < p.series.size() ? ", \\" : "")
         << "\n";
    }
  }
  if (multi) gp << "unset multiplot\n";
  WriteFileAtomic(dir / (fig.name + ".gp"), gp.str());
}

// The series "label" of column `y` against column `x` (default t_s) of a run, if it has both.
std::optional<PlotSeries> RunSeries(const NamedRun& run, const std::string& y,
                                    const std::string& label, int color, int dash,
                                    const std::string& x = "t_s") {
  auto xs = TraceColumnValues(*run.result, x);
  auto ys = TraceColumnValues(*run.result, y);
  // A column of NaN only (a signal the run's controller does not have) is no series: gnuplot
  // refuses a plot without a valid point.
  if (!xs || !ys || std::none_of(ys->begin(), ys->end(), [](double v) { return std::isfinite(v); }))
    return std::nullopt;
  return PlotSeries{label, std::move(*xs), std::move(*ys), color, dash};
}

// Each run's column `y` as one series (colour by run); skips runs without it.
PlotPanel PerRunPanel(const std::vector<NamedRun>& runs, const std::string& title,
                      const std::string& ylabel, const std::string& y, const std::string& x = "t_s",
                      const std::string& xlabel = "time [s]") {
  PlotPanel p{title, xlabel, ylabel, {}, ""};
  for (size_t b = 0; b < runs.size(); ++b) {
    if (auto s = RunSeries(runs[b], y, runs[b].name, static_cast<int>(b + 1), 1, x)) {
      p.series.push_back(std::move(*s));
    }
  }
  return p;
}

}  // namespace

std::optional<std::vector<double>> TraceColumnValues(const RunResult& run,
                                                     const std::string& name) {
  const auto c = run.trace.FindColumn(name);
  if (!c) return std::nullopt;
  std::vector<double> out(run.trace.rows());
  for (size_t i = 0; i < out.size(); ++i) out[i] = run.trace.at(i, *c);
  return out;
}

std::vector<std::string> WriteCarFigureSources(const std::filesystem::path& dir,
                                               const std::vector<NamedRun>& runs,
                                               const std::string& title) {
  std::vector<PlotFigure> figs;
  figs.push_back({"car_speed",
                  "Vehicle speed - " + title,
                  {PerRunPanel(runs, "vehicle speed", "v [m/s]", "v_mps")}});
  PlotFigure slip{"car_slip", "Wheel slip and its reference - " + title, {}, 2};
  for (const std::string_view w : kCarWheelNames) {
    const std::string wheel(w);
    PlotPanel p = PerRunPanel(runs, wheel, "slip κ [-]", wheel + "_slip");
    // λd per run, dashed in the run's colour: a strategy or an identified reference differs by run.
    for (size_t b = 0; b < runs.size(); ++b) {
      if (auto s = RunSeries(runs[b], wheel + "_slip_ref", runs[b].name + ": λd",
                             static_cast<int>(b + 1), 2)) {
        p.series.push_back(std::move(*s));
      }
    }
    p.yrange = "[-0.05:1.05]";
    slip.panels.push_back(std::move(p));
  }
  figs.push_back(std::move(slip));
  figs.push_back({"car_yaw_rate",
                  "Yaw rate - " + title,
                  {PerRunPanel(runs, "yaw rate r", "r [deg/s]", "yaw_rate_degps")}});
  figs.push_back(
      {"car_path",
       "Path of the CG - " + title,
       {PerRunPanel(runs, "road y over x (> 0: left)", "y [m]", "y_m", "x_m", "x [m]")}});
  std::vector<std::string> names;
  for (const PlotFigure& f : figs) {
    WritePlotFigure(dir, f);
    names.push_back(f.name);
  }
  return names;
}

std::vector<std::string> WriteEstimateFigureSources(const std::filesystem::path& dir,
                                                    const std::vector<NamedRun>& runs,
                                                    const std::string& title) {
  std::vector<std::string> names;
  // Estimated against true vehicle speed: solid true, dashed estimate, one colour per run.
  PlotPanel speed{"true (solid) and estimated (dashed)", "time [s]", "v [m/s]", {}, ""};
  for (size_t b = 0; b < runs.size(); ++b) {
    auto est =
        RunSeries(runs[b], "v_est_mps", runs[b].name + ": estimate", static_cast<int>(b + 1), 2);
    if (!est) continue;
    if (auto v =
            RunSeries(runs[b], "v_mps", runs[b].name + ": true v", static_cast<int>(b + 1), 1)) {
      speed.series.push_back(std::move(*v));
    }
    speed.series.push_back(std::move(*est));
  }
  if (!speed.series.empty()) {
    WritePlotFigure(
        dir,
        {"speed_estimate", "Vehicle speed, estimated and true - " + title, {std::move(speed)}});
    names.push_back("speed_estimate");
  }
  // The reference the ECU tracks (identified λ*) against the true λ* under the wheel.
  // The wheels' column prefixes: none for the quarter car's one wheel, fl_ ... rr_ on the car.
  const bool car = !runs.empty() && !runs.front().result->trace.HasColumn("slip");
  std::vector<std::string> prefixes;
  if (car) {
    for (const std::string_view w : kCarWheelNames) prefixes.push_back(std::string(w) + "_");
  } else {
    prefixes.push_back("");
  }
  PlotFigure opt{"slip_optimum", "Identified and true optimal slip λ* - " + title, {}, car ? 2 : 1};
  bool any = false;
  for (const std::string& w : prefixes) {
    PlotPanel p{w.empty() ? "wheel" : w.substr(0, 2),
                "time [s]",
                "λ [-]: reference (solid), true λ* (dashed)",
                {},
                ""};
    for (size_t b = 0; b < runs.size(); ++b) {
      auto truth = RunSeries(runs[b], w + "slip_opt_true", runs[b].name + ": true λ*",
                             static_cast<int>(b + 1), 2);
      if (!truth) continue;
      if (auto ref = RunSeries(runs[b], w + "slip_ref", runs[b].name + ": λd",
                               static_cast<int>(b + 1), 1)) {
        p.series.push_back(std::move(*ref));
      }
      p.series.push_back(std::move(*truth));
      any = true;
    }
    opt.panels.push_back(std::move(p));
  }
  if (any) {
    WritePlotFigure(dir, opt);
    names.push_back("slip_optimum");
  }
  return names;
}

std::vector<std::string> WriteFigureSources(const std::filesystem::path& dir,
                                            const std::vector<NamedRun>& runs,
                                            const std::string& title) {
  std::vector<std::string> names;
  // The paper's figures are the quarter car's: its rows, read once per run.
  std::vector<std::vector<TraceRow>> rows;
  for (const NamedRun& run : runs) rows.push_back(QuarterRows(run.result->trace));
  auto rows_of = [&](const NamedRun* run) -> const std::vector<TraceRow>& {
    return rows[static_cast<size_t>(run - runs.data())];
  };
  for (const Figure& fig : PaperFigures()) {
    std::vector<const NamedRun*> shown;
    for (const NamedRun& run : runs) {
      const std::vector<TraceRow>& r = rows_of(&run);
      const bool has_model = !r.empty() && !std::isnan(r.back().d_hat);
      if (!fig.model_runs_only || has_model) shown.push_back(&run);
    }
    if (shown.empty()) continue;
    // Data: one block per run (separated by two blank lines), columns t, then each series.
    std::ostringstream dat;
    dat << "# " << fig.title << " — " << title << "\n";
    for (size_t b = 0; b < shown.size(); ++b) {
      dat << "# block " << b << ": " << shown[b]->name << "\n# t_s";
      for (const Series& s : fig.series) dat << "\t" << s.label;
      dat << "\n";
      for (const TraceRow& r : rows_of(shown[b])) {
        dat << FormatDouble(r.t_s);
        for (const Series& s : fig.series)
          dat << "\t" << FormatDouble(s.value(r, shown[b]->wheel_radius_m));
        dat << "\n";
      }
      dat << "\n\n";
    }
    WriteFileAtomic(dir / (std::string(fig.name) + ".dat"), dat.str());

    std::ostringstream gp;
    gp << "# " << fig.title << ". Re-run inside this folder: gnuplot " << fig.name << ".gp\n"
       << "set terminal pngcairo size 1100," << (fig.zoom_on_reference ? 900 : 620)
       << " noenhanced font 'DejaVu Sans,11'\n"
       << "set output '" << fig.name << ".png'\n"
       << "set xlabel 'time [s]'\nset ylabel " << GnuplotQuote(fig.ylabel) << "\n"
       << "set grid\nset key outside right top\nset datafile missing 'nan'\n";
    if (fig.robust_range) {
      std::vector<double> all;
      for (const NamedRun* run : shown) {
        for (const TraceRow& r : rows_of(run)) {
          for (const Series& s : fig.series) {
            const double v = s.value(r, run->wheel_radius_m);
            if (std::isfinite(v)) all.push_back(v);
          }
        }
      }
      if (all.size() > 10) {
        std::sort(all.begin(), all.end());
        const double lo = all[all.size() / 100], hi = all[all.size() - 1 - all.size() / 100];
        const double pad = 0.2 * std::max(hi - lo, 1e-9);
        gp << "# y range: 1st-99th percentile of the data, padded 20 %\n"
           << "set yrange [" << FormatDouble(lo - pad) << ":" << FormatDouble(hi + pad) << "]\n";
      }
    }
    std::ostringstream plot;
    plot << "plot \\\n";
    bool first = true;
    for (size_t b = 0; b < shown.size(); ++b) {
      for (size_t k = 0; k < fig.series.size(); ++k) {
        if (fig.series[k].first_run_only && b > 0) continue;
        if (!first) plot << ", \\\n";
        first = false;
        const bool per_run = fig.series.size() > 1 && !fig.series[k].first_run_only;
        const std::string label = fig.series[k].first_run_only ? fig.series[k].label
                                  : per_run ? shown[b]->name + ": " + fig.series[k].label
                                            : shown[b]->name;
        plot << "  '" << fig.name << ".dat' index " << b << " using 1:" << (k + 2)
             << " with lines lw 1.5 lc "
             << (fig.series[k].first_run_only ? "rgb 'black'" : std::to_string(b + 1)) << " dt "
             << (k + 1) << " title " << GnuplotQuote(label);
      }
    }
    plot << "\n";
    const std::string full_title = std::string(fig.title) + " - " + title;
    if (fig.zoom_on_reference) {
      const double ref = rows_of(shown.front()).back().slip_ref;
      gp << "set multiplot layout 2,1 title " << GnuplotQuote(full_title) << "\n"
         << "set title 'full range'\n"
         << plot.str() << "set title 'zoom: reference ±30 %'\n"
         << "set yrange [" << FormatDouble(0.7 * ref) << ":" << FormatDouble(1.3 * ref) << "]\n"
         << plot.str() << "unset multiplot\n";
    } else {
      gp << "set title " << GnuplotQuote(full_title) << "\n" << plot.str();
    }
    WriteFileAtomic(dir / (std::string(fig.name) + ".gp"), gp.str());
    names.push_back(fig.name);
  }
  return names;
}

std::string RenderFigures(const std::filesystem::path& dir,
                          const std::vector<std::string>& figures) {
  for (const std::string& fig : figures) {
    const std::string script = fig + ".gp";
    const pid_t pid = fork();
    if (pid < 0) return "cannot start gnuplot (fork failed)";
    if (pid == 0) {
      if (chdir(dir.c_str()) != 0) _exit(126);
      execlp("gnuplot", "gnuplot", script.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
      if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
        return "gnuplot not found: install Debian's gnuplot-nox (scripts/bootstrap does)";
      }
      return "gnuplot failed on " + (dir / script).string();
    }
  }
  return "";
}

}  // namespace brakelab
