#include "direction_options.h"

#include "cli_args.h"
#include "headmotion/synthesis/direction.h"

namespace headmotion::cli {

void AddDirectionOptions(CLI::App* command, synthesis::DirectionParams* direction) {
  command
      ->add_option("--style", direction->styles,
                   "Draw the motion from the takes with these styles (speakers or manifest style "
                   "tags, comma-separated; db info lists them)")
      ->delimiter(',');
  command
      ->add_option("--style-weight", direction->style_weight,
                   "With --style: prefer the styled takes, a candidate from another take paying "
                   "this much segment cost, instead of using them only (0)")
      ->check(Number(0, 1000))
      ->capture_default_str();
  command
      ->add_option("--activity", direction->activity,
                   "How often and how quickly the head moves, independently of --intensity: "
                   "below 1 calmer, above 1 busier")
      ->check(Number(0.1, 10))
      ->capture_default_str();
}

int CheckDirection(const database::Database& db, const synthesis::DirectionParams& direction) {
  Result<synthesis::Direction> prepared = synthesis::PrepareDirection(db, direction);
  return prepared ? 0 : ReportError(prepared.error());
}

}  // namespace headmotion::cli
