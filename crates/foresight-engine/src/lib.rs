//! The service's decisions, sans-IO: what foresight does with what it observes, driven by
//! explicit time.
//!
//! Observations go in ([`Engine::observe`]: detections, ranges, interactions, robot
//! states; [`Engine::robot_alive`]: a robot's liveliness), a belief round is asked for with
//! an explicit `now` ([`Engine::round`]), and out come the beliefs that changed and one
//! placement per available live robot, plus [`EngineCounters`] that account for every
//! input not used. No sockets, no tasks, no clock: the Zenoh node, the ROS 2 and LCM
//! adapters, replay and the day simulation all drive this one type, the way mini-redis
//! keeps its `Db` apart from its connection handlers. Tested without a socket, in virtual
//! time (`tests/`).
//!
//! One state per person: the tracker's track carries the person's belief state
//! ([`PersonState`]: the last published belief, or the recursive goal filter), so a
//! person's track, last region and belief are created and expire together.

mod engine;
mod latency;
mod leadership;
mod learning;
mod placing;
mod robots;

pub use engine::{
    BeliefOut, Claim, Engine, EngineCounters, EngineSettings, Handover, PeerPerson, PeerRound, PersonHandoff,
    PersonMemory, PersonState, PlacementOut, Round,
};
pub use latency::{LatencyObjective, PlacementObjective};
pub use leadership::{Leadership, LeadershipSettings, Role, StepDown, Transition};
pub use learning::{Learned, LearningCounters, LearningSettings, PriorInUse, SiteLearning};
pub use placing::{placement_goals, PlacementGoal};
pub use robots::{LiftRobots, Robot, Robots};
