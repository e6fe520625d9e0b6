//! `[learning]`: online learning of the interaction model, per site.

use super::*;

/// `[learning]`: online learning of the interaction model, per site.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub(crate) struct RawLearning {
    pub(crate) enabled: bool,
    /// The learned counts; default `learned/SITE.csv` beside the config file.
    pub(crate) state_file: String,
    /// Weight of the configured model's counts in the posterior.
    pub(crate) weight: f64,
    pub(crate) max_per_person_per_hour: u32,
    pub(crate) max_per_sensor_per_hour: u32,
    /// Predict with whichever of the configured model and the posterior has predicted the
    /// site's walks better (`false`: always the posterior).
    pub(crate) choose: bool,
    /// How far ahead, in nats, the posterior must be to be used.
    pub(crate) choice_margin_nats: f64,
}

impl Default for RawLearning {
    fn default() -> Self {
        let d = LearningSettings::default();
        Self {
            enabled: false,
            state_file: String::new(),
            weight: d.weight,
            max_per_person_per_hour: d.max_per_person_per_hour,
            max_per_sensor_per_hour: d.max_per_sensor_per_hour,
            choose: d.choose,
            choice_margin_nats: d.choice_margin_nats,
        }
    }
}

impl RawLearning {
    pub(crate) fn validate(
        self,
        site: &str,
        base: &Path,
        invalid: &dyn Fn(&'static str, String) -> ConfigError,
    ) -> Result<Option<LearningConfig>, ConfigError> {
        if !(self.weight.is_finite() && self.weight >= 0.0) {
            return Err(invalid("learning.weight", format!("must be a finite number ≥ 0, not {}", self.weight)));
        }
        if !(self.choice_margin_nats.is_finite() && self.choice_margin_nats >= 0.0) {
            return Err(invalid(
                "learning.choice_margin_nats",
                format!("must be a finite number ≥ 0, not {}", self.choice_margin_nats),
            ));
        }
        for (key, v) in [
            ("learning.max_per_person_per_hour", self.max_per_person_per_hour),
            ("learning.max_per_sensor_per_hour", self.max_per_sensor_per_hour),
        ] {
            if v == 0 {
                return Err(invalid(key, "must be at least 1".into()));
            }
        }
        if !self.enabled {
            return Ok(None);
        }
        let file = if self.state_file.is_empty() { format!("learned/{site}.csv") } else { self.state_file };
        Ok(Some(LearningConfig {
            state_file: base.join(file),
            settings: LearningSettings {
                weight: self.weight,
                max_per_person_per_hour: self.max_per_person_per_hour,
                max_per_sensor_per_hour: self.max_per_sensor_per_hour,
                choose: self.choose,
                choice_margin_nats: self.choice_margin_nats,
            },
        }))
    }
}

/// A validated, enabled `[learning]`.
#[derive(Debug, Clone, PartialEq)]
pub struct LearningConfig {
    /// Where the learned counts are kept, resolved against the config file's directory.
    pub state_file: PathBuf,
    pub settings: LearningSettings,
}
