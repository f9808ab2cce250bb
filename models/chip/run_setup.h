// The one door from a command to the chip. Every command that runs a model (`rbsim run`,
// `rays`, `sweep`, `demo`) prepares its inputs here before any output exists, then traces
// through make_trace_engine (engine/trace_engine.h), which builds the golden engine or a
// ChipEngine (chip_engine.h) alike.
#pragma once

#include <string>
#include <vector>

#include "config/arch_params.h"
#include "render/run_config.h"
#include "scene/scene.h"
#include "scene/settings.h"

namespace rbsim::tlm {

// A scene for settings.render.model (golden, lt or at) on the architecture `arch` (a
// built-in name or a file) with `arch_sets` (resolve_arch's overrides): split to the chip's
// registers (arch.max_order, arch.max_net; golden too, so every model traces the same
// pieces; `source` names the scene in errors) and, for the chip, checked against the
// architecture. Returns the resolved architecture (golden without overrides: the
// defaults). Throws InputError; `model_flag` names what chose the model in the message of a
// run the chip cannot do ("render.model=lt", "--model lt").
ArchParams prepare_scene(Scene& scene, const std::string& source, const Settings& settings,
                         const std::string& arch, const std::vector<std::string>& arch_sets,
                         const std::string& model_flag);

// A run config (`rbsim run`, a sweep point): prepare_scene on its scene with the materials
// bound to the pieces (fit_run_to_chip), and the resolved architecture that
// config.resolved.yaml comments (config.arch_resolved_yaml, when the chip runs or arch_set
// changes the architecture).
ArchParams prepare_run(RunConfig& config);

}  // namespace rbsim::tlm
