#pragma once

namespace loopbench {
// The version of every loopbench tool, written into generator blocks and run.json; bump with
// format or algorithm changes.
inline constexpr char kLoopbenchVersion[] = "0.2.0";
}  // namespace loopbench
