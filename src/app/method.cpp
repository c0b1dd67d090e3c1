#include "method.hpp"

#include <sstream>

#include "panflow/dem/engine.hpp"
#include "panflow/sim/engine.hpp"

namespace panflow::app {

namespace {

class EventDriven final : public SimulationMethod {
 public:
  EventDriven(const sim::SimConfig& c, const sim::ParticleState& s, double t0)
      : engine_(c, s, t0) {}
  void advanceTo(double t) override { engine_.advanceTo(t); }
  double time() const override { return engine_.time(); }
  sim::Frame takeFrame() override {
    sim::Frame f = engine_.takeFrame();
    events_ = f.counts.total();
    return f;
  }
  std::uint64_t work() const override { return events_; }
  std::string summary() const override {
    std::ostringstream s;
    s << "method = \"event-driven\"\n";
    s << "root_iterations = " << engine_.rootIterations() << "\n";
    return s.str();
  }

 private:
  sim::Engine engine_;
  std::uint64_t events_ = 0;
};

class SoftSphere final : public SimulationMethod {
 public:
  SoftSphere(const sim::SimConfig& c, const sim::ParticleState& s, double t0,
             const dem::DemParams& p)
      : engine_(c, s, t0, p) {}
  void advanceTo(double t) override { engine_.advanceTo(t); }
  double time() const override { return engine_.time(); }
  sim::Frame takeFrame() override { return engine_.takeFrame(); }
  std::uint64_t work() const override { return engine_.steps(); }
  std::string summary() const override {
    const dem::ContactLaws& laws = engine_.laws();
    std::ostringstream s;
    s.precision(6);
    s << "method = \"dem\"  # soft spheres; events_by_kind count contacts begun, rebuild = "
         "neighbour-list rebuilds\n";
    s << "dem_time_step = " << engine_.timeStep() << "  # s\n";
    s << "dem_contact_time = " << laws.shortest_contact_time
      << "  # s, shortest contact (undamped pair)\n";
    s << "dem_steps = " << engine_.steps() << "\n";
    s << "dem_max_overlap = " << engine_.maxOverlap() << "  # fraction of sigma, deepest seen\n";
    return s.str();
  }

 private:
  dem::DemEngine engine_;
};

}  // namespace

std::unique_ptr<SimulationMethod> SimulationMethod::make(const io::Scene& scene,
                                                         const sim::SimConfig& config,
                                                         const sim::ParticleState& state,
                                                         double t0) {
  if (scene.method == io::Method::Dem)
    return std::make_unique<SoftSphere>(config, state, t0, scene.dem);
  return std::make_unique<EventDriven>(config, state, t0);
}

}  // namespace panflow::app
