#include "slam/loop/match_types.h"

namespace loopbench::loop {

const char* OriginName(MatchOrigin origin) {
  switch (origin) {
    case MatchOrigin::kInitial:
      return "initial";
    case MatchOrigin::kCircle:
      return "circle";
    case MatchOrigin::kKlt:
      return "klt";
    case MatchOrigin::kGrow:
      return "grow";
    case MatchOrigin::kSift:
      return "sift";
    case MatchOrigin::kGuided:
      return "guided";
  }
  return "unknown";
}

}  // namespace loopbench::loop
