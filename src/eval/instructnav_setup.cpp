#include "src/eval/instructnav_setup.h"

#include <string>

#include "src/eval/config.h"
#include "src/eval/shf_setup.h"

namespace bn {

void AddInstructNavConfigKeys(ConfigSchema& s) {
  s.Bool("policy.intuition", true,
         "InstructNav-GT: the GPT-4V intuition call with the scan panorama (InstructNav); false: the scrutinized "
         "code, where it is commented out (I = 0, the fusion still divides by 4)");
  s.Bool("policy.strip_spaces", true,
         "InstructNav-GT: remove every space of the DCoN reply before parsing (the code: 'Move Forward' -> "
         "'MoveForward' selects no action map); false keeps spaces and matches 'Move Forward' to Move_Forward");
  s.Int("policy.max_parse_attempts", 10, ConfigRange::Closed(1, 100),
        "InstructNav-GT: requests per DCoN / intuition question before the fallback (the code: 10)");
  s.Int("policy.max_tokens", 1000, ConfigRange::Closed(1, 1000000), "InstructNav-GT: max_tokens of both calls (the code: 1000)");
  s.Int("policy.jpeg_quality", 95, ConfigRange::Closed(1, 100), "InstructNav-GT: panorama JPEG quality (cv2.imencode: 95)");
  s.Enum("policy.image_detail", "none", {"none", "low", "high", "auto"},
         "InstructNav-GT: image_url.detail of the panorama (none = omitted, as the code)");
}

Result<InstructNavConfig> InstructNavConfigFromConfig(const ConfigTree& c, const FpeConfig& fpe) {
  InstructNavConfig f;
  f.fpe = fpe;
  f.intuition = c.get<bool>("policy.intuition");
  f.strip_spaces = c.get<bool>("policy.strip_spaces");
  f.tolerant_parse = c.get<std::string>("policy.parse") == "tolerant";
  f.max_parse_attempts = c.get<int>("policy.max_parse_attempts");
  f.temperature = c.get<double>("policy.temperature");
  f.max_tokens = c.get<int>("policy.max_tokens");
  f.jpeg_quality = c.get<int>("policy.jpeg_quality");
  const std::string detail = c.get<std::string>("policy.image_detail");
  f.image_detail = detail == "none" ? "" : detail;
  f.sample_seed = static_cast<uint64_t>(c.get<int64_t>("sim.seed"));
  // The llm.* keys are SHF's (one client config for every LLM policy).
  BN_ASSIGN_OR_RETURN(f.llm, LlmClientConfigFromConfig(c));
  const std::string file = c.source_file().empty() ? "config" : c.source_file();
  Status status = ValidateInstructNavConfig(f);
  if (!status.ok()) return status.With(file);
  return f;
}

}  // namespace bn
