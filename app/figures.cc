#include "brakelab/app/figures.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "brakelab/app/output.h"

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

}  // namespace

std::vector<std::string> WriteFigureSources(const std::filesystem::path& dir,
                                            const std::vector<NamedRun>& runs,
                                            const std::string& title) {
  std::vector<std::string> names;
  for (const Figure& fig : PaperFigures()) {
    std::vector<const NamedRun*> shown;
    for (const NamedRun& run : runs) {
      const bool has_model =
          !run.result->trace.empty() && !std::isnan(run.result->trace.back().d_hat);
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
      for (const TraceRow& r : shown[b]->result->trace) {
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
        for (const TraceRow& r : run->result->trace) {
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
      const double ref = shown.front()->result->trace.back().slip_ref;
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
