#include "app/output.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace brakelab {

std::string FormatDouble(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, res.ptr);
}

void WriteFileAtomic(const std::filesystem::path& path, const std::string& contents) {
  std::string tmp_name = path.filename().string();
  tmp_name.insert(0, 1, '.');
  tmp_name.append(".tmp.").append(std::to_string(getpid()));
  const std::filesystem::path tmp = path.parent_path() / tmp_name;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw std::runtime_error("write failed: " + tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error("cannot rename " + tmp.string() + " to " + path.string() + ": " +
                             ec.message());
  }
}

std::string TraceCsv(const std::vector<TraceRow>& trace) {
  std::string out = "t_s,x_m,v_mps,omega_radps,slip,slip_ref,mu,fx_n,fz_n,brake_torque_nm\n";
  out.reserve(trace.size() * 120);
  for (const TraceRow& r : trace) {
    const double cols[] = {r.t_s,      r.x_m, r.v_mps, r.omega_radps, r.slip,
                           r.slip_ref, r.mu,  r.fx_n,  r.fz_n,        r.brake_torque_nm};
    for (size_t i = 0; i < std::size(cols); ++i) {
      if (i) out += ',';
      out += FormatDouble(cols[i]);
    }
    out += '\n';
  }
  return out;
}

namespace {

std::string JsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// JSON has no NaN/inf: write null for them.
std::string JsonNumber(double x) { return std::isfinite(x) ? FormatDouble(x) : "null"; }

}  // namespace

std::string SummaryJson(const RunResult& result, const Scene& scene) {
  const RunSummary& s = result.summary;
  std::ostringstream o;
  o << "{\n";
  o << "  \"scene\": " << JsonString(scene.source) << ",\n";
  o << "  \"plant\": " << JsonString(s.plant) << ",\n";
  o << "  \"controller\": " << JsonString(s.controller) << ",\n";
  o << "  \"stopped\": " << (s.stopped ? "true" : "false") << ",\n";
  o << "  \"stopping_distance_m\": " << JsonNumber(s.stopping_distance_m) << ",\n";
  o << "  \"stopping_time_s\": " << JsonNumber(s.stopping_time_s) << ",\n";
  o << "  \"ideal_distance_m\": " << JsonNumber(s.ideal_distance_m) << ",\n";
  o << "  \"distance_ratio\": " << JsonNumber(s.distance_ratio) << ",\n";
  o << "  \"wheel_locked\": " << (s.wheel_locked ? "true" : "false") << ",\n";
  o << "  \"peak_brake_torque_nm\": " << JsonNumber(s.peak_brake_torque_nm) << ",\n";
  o << "  \"initial_speed_mps\": " << JsonNumber(scene.vehicle.initial_speed_mps) << ",\n";
  o << "  \"stop_speed_mps\": " << JsonNumber(scene.run.stop_speed_mps) << ",\n";
  o << "  \"physics_step_s\": " << JsonNumber(scene.physics_step_s) << ",\n";
  o << "  \"control_period_s\": " << JsonNumber(scene.control_period_s) << ",\n";
  o << "  \"physics_steps\": " << s.physics_steps << ",\n";
  o << "  \"wall_time_s\": " << JsonNumber(s.wall_time_s) << "\n";
  o << "}\n";
  return o.str();
}

std::string SummaryText(const RunResult& result) {
  const RunSummary& s = result.summary;
  char buf[1024];
  std::snprintf(buf, sizeof(buf),
                "plant                %s\n"
                "controller           %s\n"
                "stopped              %s\n"
                "stopping distance    %.3f m\n"
                "stopping time        %.3f s\n"
                "ideal distance       %.3f m\n"
                "distance ratio       %.4f\n"
                "wheel locked         %s\n"
                "peak brake torque    %.1f N·m\n"
                "wall time            %.3f s (%ld physics steps)\n",
                s.plant.c_str(), s.controller.c_str(), s.stopped ? "yes" : "no (max_time_s)",
                s.stopping_distance_m, s.stopping_time_s, s.ideal_distance_m, s.distance_ratio,
                s.wheel_locked ? "yes" : "no", s.peak_brake_torque_nm, s.wall_time_s,
                s.physics_steps);
  return buf;
}

}  // namespace brakelab
