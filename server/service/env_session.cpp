#include "server/service/env_session.h"

#include "idl/langground.h"
#include "server/sim/kinematics.h"

namespace langground::service {

void fill_observation(EnvSession& s, wire::Observation& obs) {
  const int w = s.renderer->width(), h = s.renderer->height();
  auto& rgb = obs.rgb();
  rgb.resize(static_cast<size_t>(w) * h * 3);  // capacity is kept between steps
  const sim::EpisodeState& st = s.env.state();
  s.renderer->render(st, rgb.data());
  obs.width(static_cast<uint32_t>(w));
  obs.height(static_cast<uint32_t>(h));
  obs.instruction() = s.env.instruction().text;
  obs.step(st.step);
  obs.episode(s.episodes);
  obs.scenario_version(static_cast<uint32_t>(s.env.scenario().version));
  obs.max_steps(static_cast<uint32_t>(s.env.scenario().max_steps));
  auto& truth = obs.truth();
  truth.agent().x(st.agent.x);
  truth.agent().y(st.agent.y);
  truth.agent().angle_deg(sim::bam_to_degrees(st.agent.angle));
  const auto& classes = s.env.scenario().classes;
  auto& objs = truth.objects();
  objs.resize(st.objects.size());
  for (size_t k = 0; k < st.objects.size(); ++k) {
    const sim::PlacedObject& p = st.objects[k];
    objs[k].class_index(p.class_index);
    objs[k].class_name() = classes[p.class_index].name;
    objs[k].x(p.x);
    objs[k].y(p.y);
  }
  truth.correct_slot(st.correct_slot);
  truth.correct_class(st.objects.empty() ? -1 : st.objects[st.correct_slot].class_index);
  truth.instruction_index(st.instruction_index);
}

}  // namespace langground::service
