# The predictor's belief about one person's next navigation goal (foresight's
# GoalBelief, proto/foresight/v1/prediction.proto). One message per person and round.
# header.stamp: the belief's time; header.frame_id: "map".
std_msgs/Header header
string person_id
# The person's pose in the map frame: metres, radians counter-clockwise from +x.
geometry_msgs/Pose2D person_pose
# false: the person's last interaction was not observed (last_region_id is 0).
bool has_last_region
uint32 last_region_id
# The activity regions, sorted by probability, descending (same length).
uint32[] region_ids
float64[] probabilities
# The building level of person_pose, by name as in the building file (e.g. "L1"): the
# site's level; empty when the site's map names no level.
string level
