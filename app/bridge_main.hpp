#pragma once
// The hardware bridge's commands (docs/bridge-protocol.md):
//   phstudio rig-sim [--bind HOST:PORT] [--robot finger|finger2|cbha] [--faults LIST] [--seed N]
//                    [--stiffness F] [--duration S]      a simulated rig on a UDP port
//   phstudio bridge --rig HOST:PORT --scene SCENE.json [--duration S] [--log FILE] [--codec json|f64]
//                    [--rate HZ] [--slew PA_PER_S] [--watchdog S] [--on-watchdog hold|vent] [--actions LIST]
//                    the console's closed loop without a window, a JSON summary at the end
#include <iosfwd>
#include <string>
#include <vector>

namespace ph::studio {

int rig_sim(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int bridge(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace ph::studio
