#include "apps/report_noise.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/check.h"
#include "sim/noise.h"
#include "sim/simulator.h"

namespace kinsim::harness {
namespace {

namespace fs = std::filesystem;

std::string Sensor(const std::string& name, const std::string& pose, const std::string& params,
                   const std::string& noise = "statistical") {
  return "  - {name: " + name + ", noise: " + noise + ", params: {" + params + "}, pose: " + pose + "}\n";
}

std::string Wall(double y) {
  return "  - {name: wall, class: background, shape: {box: {size: [40, 0.1, 30]}}, pose: {position: [0, " +
         std::to_string(y + 0.05) + ", 1]}, material: {ir_reflectance: 0.9}}\n";
}

sim::Scenario Make(const std::string& sensors, const std::string& objects) {
  return sim::ParseScenario("name: datasheet\nsensors:\n" + sensors + "objects:\n" + objects, "datasheet.yaml");
}

/// Renders `seeds` frames and calls f(frame) for sensor 0 of each.
template <typename F>
void ForFrames(const sim::Scenario& s, int seeds, F&& f) {
  sim::Simulator sim(s, sim::SimOptions{/*render_rgb=*/false});
  sim::FrameTruth truth;
  std::vector<sim::SensorFrame> frames;
  for (int seed = 1; seed <= seeds; ++seed) {
    sim.Render(0, static_cast<uint64_t>(seed), &truth, &frames);
    f(frames[0]);
  }
}

struct Row {
  std::vector<double> v;
};

std::string Table(const std::vector<std::string>& head, const std::vector<Row>& rows, int precision) {
  std::ostringstream os;
  os << "|";
  for (const auto& h : head) os << " " << h << " |";
  os << "\n|";
  for (size_t i = 0; i < head.size(); ++i) os << "---:|";
  os << "\n";
  for (const auto& r : rows) {
    os << "|";
    for (double x : r.v) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), " %.*f |", precision, x);
      os << buf;
    }
    os << "\n";
  }
  return os.str();
}

void WriteDat(const fs::path& file, const std::vector<Row>& rows) {
  std::ostringstream os;
  for (const auto& r : rows) {
    for (double x : r.v) os << x << " ";
    os << "\n";
  }
  WriteFileAtomic(file, os.str());
}

}  // namespace

void NoiseReportOptions::Check() const {
  KINSIM_THROW_UNLESS(!out.empty(), "--out: an output directory is required");
  KINSIM_THROW_UNLESS(out.string().find('\'') == std::string::npos, "--out: a path with a quote is not supported (got ",
                      out.string(), ")");
  KINSIM_THROW_UNLESS(seeds >= 1 && seeds <= 100, "--seeds: expected an integer in [1, 100] (got ", seeds, ")");
}

std::string WriteNoiseReport(const NoiseReportOptions& options) {
  options.Check();
  std::error_code ec;
  fs::create_directories(options.out, ec);
  if (ec) throw RuntimeError(options.out.string() + ": cannot create directory: " + ec.message());
  const std::string front = "{position: [0, 0, 1], look_at: [0, 3, 1]}";
  const sim::KinectParams defaults;
  const double fb = defaults.FocalBaseline();

  // sigma_z and depth steps against distance, fronto-parallel walls, no device bias.
  std::vector<Row> walls;
  for (double z = 0.8; z <= 4.0 + 1e-9; z += 0.2) {
    double sum = 0, sum2 = 0;
    size_t n = 0, total = 0;
    std::set<float> values;
    ForFrames(Make(Sensor("k0", front, "bias: none"), Wall(z)), options.seeds, [&](const sim::SensorFrame& f) {
      for (size_t i = 0; i < f.noisy.depth_m.size(); ++i) {
        ++total;
        const float d = f.noisy.depth_m.data()[i];
        if (d <= 0) continue;
        sum += d - z;
        sum2 += (d - z) * (d - z);
        ++n;
        values.insert(d);
      }
    });
    const double mean = sum / std::max<size_t>(n, 1);
    const double sd = std::sqrt(std::max(0.0, sum2 / std::max<size_t>(n, 1) - mean * mean));
    std::vector<float> v(values.begin(), values.end()), steps;
    for (size_t i = 1; i < v.size(); ++i) steps.push_back(v[i] - v[i - 1]);
    std::sort(steps.begin(), steps.end());
    const double step = steps.empty() ? 0 : steps[steps.size() / 2];
    // The speckle model on the same wall: sigma after dropping gross mismatches (beyond five
    // times Nguyen's sigma or a step), which are counted apart.
    const double nguyen = sim::AxialSigma(defaults, z, 0);
    double ssum = 0, ssum2 = 0;
    size_t sn = 0, svalid = 0, stotal = 0;
    ForFrames(Make(Sensor("k0", front, "", "speckle"), Wall(z)), options.seeds, [&](const sim::SensorFrame& f) {
      for (size_t i = 0; i < f.noisy.depth_m.size(); ++i) {
        ++stotal;
        const float d = f.noisy.depth_m.data()[i];
        if (d <= 0) continue;
        ++svalid;
        if (std::abs(d - z) > 5 * std::max(nguyen, z * z / (8 * fb))) continue;
        ssum += d - z;
        ssum2 += (d - z) * (d - z);
        ++sn;
      }
    });
    const double smean = sn ? ssum / sn : 0, ssd = sn ? std::sqrt(std::max(0.0, ssum2 / sn - smean * smean)) : 0;
    walls.push_back({{z, 1000 * sd, 1000 * nguyen, 1000 * step, 1000 * z * z / (8 * fb),
                      static_cast<double>(n) / std::max<size_t>(total, 1), 1000 * ssd,
                      static_cast<double>(svalid) / std::max<size_t>(stotal, 1),
                      svalid ? 1.0 - static_cast<double>(sn) / svalid : 0.0}});
  }

  // Dropout against incidence: a plane 2 m away turned by theta, measured at the image centre.
  std::vector<Row> tilt;
  for (int deg = 0; deg <= 85; deg += 5) {
    const std::string plane = "  - {name: p, class: background, shape: {box: {size: [8, 0.05, 8]}}, pose: {position: [0, 2.025, 1], "
                              "rotation: {rpy_deg: [0, 0, " + std::to_string(deg) + "]}}, material: {ir_reflectance: 0.9}}\n";
    size_t valid = 0, n = 0;
    double sum = 0, sum2 = 0;
    ForFrames(Make(Sensor("k0", front, "bias: none"), plane), options.seeds, [&](const sim::SensorFrame& f) {
      for (int v = 220; v < 260; ++v)
        for (int u = 300; u < 340; ++u) {
          if (f.ideal.depth_m(u, v) <= 0) continue;
          ++n;
          if (f.noisy.depth_m(u, v) <= 0) continue;
          ++valid;
          const double e = f.noisy.depth_m(u, v) - f.ideal.depth_m(u, v);
          sum += e;
          sum2 += e * e;
        }
    });
    const double mean = valid ? sum / valid : 0, sd = valid ? std::sqrt(std::max(0.0, sum2 / valid - mean * mean)) : 0;
    tilt.push_back({{static_cast<double>(deg), n ? 1.0 - static_cast<double>(valid) / n : 1.0, 1000 * sd,
                     1000 * sim::AxialSigma(defaults, 2.0, deg * M_PI / 180)}});
  }

  // Dropout against distance on a floor seen from 1 m up (the far floor fades, seed 000).
  std::vector<Row> floor;
  {
    const std::string floor_obj = "  - {name: floor, class: background, shape: {plane: {size: [12, 24]}}, material: {ir_reflectance: 0.6}}\n";
    std::vector<size_t> seen(17, 0), kept(17, 0);
    ForFrames(Make(Sensor("k0", "{position: [0, 0, 1], look_at: [0, 3, 0.4]}", "bias: none"), floor_obj), options.seeds,
              [&](const sim::SensorFrame& f) {
                for (size_t i = 0; i < f.ideal.depth_m.size(); ++i) {
                  const float z = f.ideal.depth_m.data()[i];
                  if (z <= 0) continue;
                  const int bin = static_cast<int>((z - 0.8) / 0.2);
                  if (bin < 0 || bin >= 17) continue;
                  ++seen[bin];
                  kept[bin] += f.noisy.depth_m.data()[i] > 0;
                }
              });
    for (int b = 0; b < 17; ++b)
      if (seen[b] > 0) floor.push_back({{0.9 + 0.2 * b, 1.0 - static_cast<double>(kept[b]) / seen[b]}});
  }

  // Interference, in two set-ups: a second Kinect 1.5 m beside the first on a wall at 3 m, and
  // two Kinects facing each other across a room, both looking down at the floor and a box
  // between them (seed 001's rig). "Where both project" is where the second projector's light
  // falls in the first Kinect's image (the ground-truth ir_other of the two-Kinect render).
  std::vector<Row> interference;
  {
    struct Setup {
      double id;
      std::string first, second, objects;
    };
    const std::string room = "  - {name: floor, class: background, shape: {plane: {size: [10, 10]}}, pose: {position: [0, 2.5, 0]}, "
                             "material: {ir_reflectance: 0.8}}\n"
                             "  - {name: box, class: stationary, shape: {box: {size: [0.5, 0.5, 0.5]}}, pose: {position: [0, 2.5, 0.25]}}\n";
    const std::vector<Setup> setups = {
        {1, Sensor("k0", front, "bias: none"), Sensor("k1", "{position: [1.5, 0, 1], look_at: [1.5, 3, 1]}", "bias: none"),
         Wall(3.0)},
        {2, Sensor("k0", "{position: [0, 0, 1.2], look_at: [0, 2.5, 0.3]}", "bias: none"),
         Sensor("k1", "{position: [0, 5, 1.2], look_at: [0, 2.5, 0.3]}", "bias: none"), room},
    };
    for (const Setup& setup : setups) {
      Image<uint8_t> both;  // k0's pixels that k1's projector also lights
      ForFrames(Make(setup.first + setup.second, setup.objects), 1, [&](const sim::SensorFrame& f) {
        both = Image<uint8_t>(f.ideal.depth_m.width(), f.ideal.depth_m.height(), 0);
        for (size_t i = 0; i < both.size(); ++i)
          both.data()[i] = f.ideal.depth_m.data()[i] > 0 && !f.ideal.ir_other.empty() && f.ideal.ir_other.data()[i] > 0;
      });
      for (int kinects = 1; kinects <= 2; ++kinects) {
        size_t dropped = 0, overlap_dropped = 0, overlap = 0, seen = 0;
        ForFrames(Make(setup.first + (kinects == 2 ? setup.second : ""), setup.objects), options.seeds,
                  [&](const sim::SensorFrame& f) {
                    for (size_t i = 0; i < f.noisy.depth_m.size(); ++i) {
                      if (f.ideal.depth_m.data()[i] <= 0) continue;  // no surface or shadow: not interference
                      const bool drop = f.noisy.depth_m.data()[i] <= 0;
                      ++seen, dropped += drop;
                      if (both.data()[i]) ++overlap, overlap_dropped += drop;
                    }
                  });
        interference.push_back({{setup.id, static_cast<double>(kinects), static_cast<double>(dropped) / std::max<size_t>(seen, 1),
                                 static_cast<double>(overlap_dropped) / std::max<size_t>(overlap, 1),
                                 static_cast<double>(overlap) / std::max<size_t>(seen, 1)}});
      }
    }
  }

  WriteDat(options.out / "sigma_steps.dat", walls);
  WriteDat(options.out / "incidence.dat", tilt);
  WriteDat(options.out / "floor.dat", floor);
  WriteDat(options.out / "interference.dat", interference);
  std::ostringstream md;
  md << "# kinsim noise datasheet (`noise: statistical`, " << options.seeds << " seeds per point)\n\n"
     << "## Axial noise and depth steps on fronto-parallel walls (statistical: bias off)\n\n"
     << Table({"z (m)", "sigma_z statistical (mm)", "Nguyen sigma_z (mm)", "median step (mm)", "z^2/(8fb) (mm)",
               "valid fraction", "sigma_z speckle (mm)", "speckle valid", "speckle mismatches"}, walls, 3)
     << "\n## Incidence: plane at 2 m turned by theta, image centre\n\n"
     << Table({"theta (deg)", "dropout fraction", "sigma measured (mm)", "Nguyen sigma_z(2 m, theta) (mm)"}, tilt, 3)
     << "\n## Floor seen from 1 m up: dropout against distance\n\n"
     << Table({"z (m)", "dropout fraction"}, floor, 3)
     << "\n## Interference (set-up 1: side by side on a wall at 3 m; 2: facing each other across a floor and a box)\n\n"
     << Table({"set-up", "Kinects", "dropout (surfaces seen)", "dropout (where both project)", "share where both project"},
              interference, 3)
     << "\n";

  // Plots, when gnuplot is there.
  const std::string script =
      "set terminal pngcairo size 800,520 font 'sans,10'\nset grid\nset key top left\n"
      "set output 'sigma.png'\nset title 'Axial noise vs distance'\nset xlabel 'z (m)'\nset ylabel 'sigma_z (mm)'\n"
      "plot 'sigma_steps.dat' u 1:2 w lp t 'statistical (measured)', '' u 1:7 w lp t 'speckle (measured)', "
      "'' u 1:3 w l t 'Nguyen et al. 2012'\n"
      "set output 'steps.png'\nset title 'Distinct depth steps vs distance'\nset ylabel 'step (mm)'\n"
      "plot 'sigma_steps.dat' u 1:4 w lp t 'statistical (measured)', '' u 1:5 w l t 'z^2/(8fb)'\n"
      "set output 'incidence.png'\nset title 'Dropout vs incidence (plane at 2 m)'\nset xlabel 'theta (deg)'\n"
      "set ylabel 'dropout fraction'\nplot 'incidence.dat' u 1:2 w lp t 'statistical'\n"
      "set output 'floor.png'\nset title 'Dropout vs distance on a floor (camera 1 m up)'\nset xlabel 'z (m)'\n"
      "plot 'floor.dat' u 1:2 w lp t 'statistical'\n"
      "set output 'interference.png'\nset title 'Interference: dropout where both projectors light'\nset style fill solid 0.6\n"
      "set boxwidth 0.35\nset xlabel 'set-up (1: side by side, 2: facing)'\nset xrange [0.4:2.6]\nset yrange [0:*]\nset xtics 1\n"
      "plot 'interference.dat' u ($1 - 0.2):($2 == 1 ? $4 : 1/0) w boxes t 'one Kinect', "
      "'' u ($1 + 0.2):($2 == 2 ? $4 : 1/0) w boxes t 'two Kinects'\n";
  WriteFileAtomic(options.out / "plots.gp", script);
  const std::string cmd = "cd '" + options.out.string() + "' && gnuplot plots.gp 2>/dev/null";
  if (std::system(cmd.c_str()) == 0) {
    md << "Plots: sigma.png, steps.png, incidence.png, floor.png, interference.png.\n";
  } else {
    md << "(gnuplot not found: no plots; the data are in *.dat.)\n";
  }
  WriteFileAtomic(options.out / "noise_datasheet.md", md.str());
  return md.str();
}

}  // namespace kinsim::harness
