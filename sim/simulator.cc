#include "sim/simulator.h"

#include "sim/motion.h"

#include "core/rng.h"

namespace kinsim::sim {
namespace {

void CountLabels(const Image<uint16_t>& label, const Image<float>* depth, std::vector<int>* counts) {
  const uint16_t* l = label.data();
  const float* d = depth ? depth->data() : nullptr;
  for (size_t i = 0; i < label.size(); ++i)
    if (l[i] != 0 && (d == nullptr || d[i] > 0.f)) ++(*counts)[l[i] - 1];
}

}  // namespace

Simulator::Simulator(const Scenario& scenario, const SimOptions& options)
    : scenario_(scenario), options_(options) {
  rays_ = std::make_unique<RayScene>(scenario, options.motion);
  if (options.render_rgb) rgb_ = std::make_unique<RgbRenderer>(scenario);
  for (const ObjectSpec& o : scenario.objects) has_skins_ = has_skins_ || o.skin != nullptr;
  // The sensors as posed at the frame being rendered; the noise models see these (speckle
  // re-renders from the sensor's pose).
  posed_ = scenario.sensors;
  for (const SensorSpec& s : posed_) {
    NoiseContext context;
    context.params = s.params;
    context.device_seed = s.params.device_seed;
    context.ir_reflectance.push_back(0.f);
    for (const ObjectSpec& o : scenario.objects) context.ir_reflectance.push_back(o.material.ir_reflectance);
    context.scene = rays_.get();
    context.sensor = &s;
    noise_.push_back(MakeNoiseModel(s.noise, context));
  }
}

Simulator::~Simulator() = default;

void Simulator::Render(int index, uint64_t seed, FrameTruth* truth, std::vector<SensorFrame>* frames) {
  const double t = index / scenario_.fps;
  rays_->SetTime(t);
  truth->index = index;
  truth->time_s = t;
  truth->world_from_object = rays_->world_from_object();
  truth->posed = rays_->posed_meshes();
  if (rgb_ && has_skins_) rgb_->UpdateMeshes(truth->posed);
  truth->world_from_depth.resize(posed_.size());
  for (size_t s = 0; s < posed_.size(); ++s)
    truth->world_from_depth[s] = posed_[s].world_from_depth = WorldFromDepth(scenario_.sensors[s], t);
  frames->resize(scenario_.sensors.size());
  const size_t n_objects = scenario_.objects.size();
  for (size_t s = 0; s < posed_.size(); ++s) {
    const SensorSpec& sensor = posed_[s];
    SensorFrame& f = (*frames)[s];
    rays_->Render(sensor, &f.ideal);
    if (noise_[s]->NeedsOtherProjectors() && posed_.size() > 1)
      rays_->OtherProjectors(posed_, s, &f.ideal);
    else
      f.ideal.ir_other = Image<float>();
    Rng rng(SubSeed(seed, sensor.name, static_cast<uint64_t>(index)));
    noise_[s]->Apply(f.ideal, rng, &f.noisy);
    f.visible_pixels.assign(n_objects, 0);
    CountLabels(f.ideal.label, &f.ideal.depth_m, &f.visible_pixels);
    f.visible_pixels_rgb.assign(n_objects, 0);
    if (rgb_) {
      const double gain = sensor.params.RgbGain(scenario_.light_level);
      rgb_->Render(sensor.params.rgb, sensor.params.WorldFromRgb(sensor.world_from_depth),
                   truth->world_from_object, &f.rgb, sensor.params.rgb_supersample, gain);
      CountLabels(f.rgb.label, nullptr, &f.visible_pixels_rgb);
      f.rgb_ideal = f.rgb.rgb;
      noise_[s]->ApplyRgb(rng, &f.rgb.rgb, gain);
    }
  }
}

}  // namespace kinsim::sim
