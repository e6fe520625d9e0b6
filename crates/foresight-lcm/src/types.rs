//! The types of `lcm/foresight.lcm`, as lcm-gen's generated code encodes them.
//!
//! Each type is described once by its [`Schema`] (field names, LCM types, array
//! dimensions, in the file's order); the fingerprint is computed from it as lcm-gen
//! computes it (`hash_update`/`hash_string_update` over member names, primitive type
//! names and dimensions, then the recursive sum over nested types, rotated left by one),
//! and the encoders follow it field by field. Tests pin both against lcm-gen's output.

/// One dimension of an array member.
#[derive(Debug, Clone, Copy)]
pub enum Dim {
    /// A fixed size (`double x[3]`).
    Const(&'static str),
    /// A size given by an earlier member (`string ids[num_ids]`).
    Var(&'static str),
}

/// An LCM member type.
#[derive(Debug, Clone, Copy)]
pub enum Ty {
    /// `int8_t`, `int16_t`, `int32_t`, `int64_t`, `byte`, `float`, `double`, `string`, `boolean`.
    Primitive(&'static str),
    /// A nested struct of the same package.
    Struct(&'static Schema),
}

/// One member of a struct.
#[derive(Debug, Clone, Copy)]
pub struct Member {
    pub name: &'static str,
    pub ty: Ty,
    pub dims: &'static [Dim],
}

/// A struct of `lcm/foresight.lcm`.
#[derive(Debug)]
pub struct Schema {
    /// The short name (`pose2d_t`).
    pub name: &'static str,
    pub members: &'static [Member],
}

const fn m(name: &'static str, ty: &'static str) -> Member {
    Member { name, ty: Ty::Primitive(ty), dims: &[] }
}
const fn s(name: &'static str, schema: &'static Schema) -> Member {
    Member { name, ty: Ty::Struct(schema), dims: &[] }
}

fn hash_update(v: i64, c: i64) -> i64 {
    // lcm-gen: v = ((v << 8) ^ (v >> 55)) + c, on int64_t (arithmetic shift).
    ((v << 8) ^ (v >> 55)).wrapping_add(c)
}

fn hash_string_update(mut v: i64, s: &str) -> i64 {
    v = hash_update(v, s.len() as i64);
    for b in s.bytes() {
        v = hash_update(v, i64::from(b as i8));
    }
    v
}

impl Schema {
    /// The struct's own hash (lcm-gen's `lcm_struct_hash`): names and primitive types of
    /// its members and their dimensions, not the names of nested types.
    pub fn base_hash(&self) -> u64 {
        let mut v: i64 = 0x1234_5678;
        for member in self.members {
            v = hash_string_update(v, member.name);
            if let Ty::Primitive(t) = member.ty {
                v = hash_string_update(v, t);
            }
            v = hash_update(v, member.dims.len() as i64);
            for dim in member.dims {
                let (mode, size) = match dim {
                    Dim::Const(s) => (0, s),
                    Dim::Var(s) => (1, s),
                };
                v = hash_update(v, mode);
                v = hash_string_update(v, size);
            }
        }
        v as u64
    }

    fn hash_recursive(&'static self, parents: &mut Vec<*const Schema>) -> u64 {
        if parents.contains(&(self as *const Schema)) {
            return 0;
        }
        parents.push(self);
        let mut h = self.base_hash();
        for member in self.members {
            if let Ty::Struct(nested) = member.ty {
                h = h.wrapping_add(nested.hash_recursive(parents));
            }
        }
        parents.pop();
        h.rotate_left(1)
    }

    /// The fingerprint that leads every encoded message of this type.
    pub fn fingerprint(&'static self) -> u64 {
        self.hash_recursive(&mut Vec::new())
    }
}

pub static POSE2D: Schema =
    Schema { name: "pose2d_t", members: &[m("x", "double"), m("y", "double"), m("theta", "double")] };
pub static ROBOT_STATE: Schema = Schema {
    name: "robot_state_t",
    members: &[m("utime", "int64_t"), m("robot_id", "string"), s("pose", &POSE2D), m("available", "boolean")],
};
pub static PLACEMENT: Schema = Schema {
    name: "placement_t",
    members: &[
        m("utime", "int64_t"),
        m("robot_id", "string"),
        s("target", &POSE2D),
        m("expected_distance_m", "double"),
        m("num_people", "int32_t"),
        Member { name: "person_ids", ty: Ty::Primitive("string"), dims: &[Dim::Var("num_people")] },
    ],
};
pub static DETECTION: Schema = Schema {
    name: "detection_t",
    members: &[
        m("utime", "int64_t"),
        m("sensor_id", "string"),
        s("sensor_pose", &POSE2D),
        m("person_id", "string"),
        m("bearing", "double"),
        m("has_range", "boolean"),
        m("range", "double"),
        m("has_body_yaw", "boolean"),
        m("body_yaw", "double"),
        m("confidence", "float"),
    ],
};
pub static RANGE_READING: Schema = Schema {
    name: "range_reading_t",
    members: &[
        m("utime", "int64_t"),
        m("sensor_id", "string"),
        s("sensor_pose", &POSE2D),
        m("person_id", "string"),
        m("bearing", "double"),
        m("range", "double"),
    ],
};
pub static INTERACTION: Schema = Schema {
    name: "interaction_t",
    members: &[
        m("utime", "int64_t"),
        m("sensor_id", "string"),
        m("person_id", "string"),
        m("object_id", "string"),
        m("object_class", "string"),
        s("position", &POSE2D),
    ],
};
pub static REGION_PROBABILITY: Schema =
    Schema { name: "region_probability_t", members: &[m("region_id", "int32_t"), m("probability", "double")] };
pub static GOAL_BELIEF: Schema = Schema {
    name: "goal_belief_t",
    members: &[
        m("utime", "int64_t"),
        m("person_id", "string"),
        s("person_pose", &POSE2D),
        m("has_last_region", "boolean"),
        m("last_region_id", "int32_t"),
        m("num_regions", "int32_t"),
        Member { name: "regions", ty: Ty::Struct(&REGION_PROBABILITY), dims: &[Dim::Var("num_regions")] },
    ],
};

/// Every struct of `lcm/foresight.lcm`, in the file's order.
pub static ALL: [&Schema; 8] =
    [&POSE2D, &ROBOT_STATE, &PLACEMENT, &DETECTION, &RANGE_READING, &INTERACTION, &REGION_PROBABILITY, &GOAL_BELIEF];

/// Why a payload is not the expected message.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DecodeError {
    #[error("{ty}: fingerprint {found:#018x} is not {expected:#018x} (another type, or another version of it)")]
    Fingerprint { ty: &'static str, expected: u64, found: u64 },
    #[error("{ty}: truncated at byte {at}")]
    Truncated { ty: &'static str, at: usize },
    #[error("{ty}: field `{field}`: {reason}")]
    Field { ty: &'static str, field: &'static str, reason: String },
    #[error("{ty}: {extra} bytes after the message")]
    Trailing { ty: &'static str, extra: usize },
}

/// Big-endian writer.
#[derive(Default)]
pub struct Writer(pub Vec<u8>);

impl Writer {
    fn i64(&mut self, v: i64) {
        self.0.extend_from_slice(&v.to_be_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.0.extend_from_slice(&v.to_be_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.0.extend_from_slice(&v.to_be_bytes());
    }
    fn f32(&mut self, v: f32) {
        self.0.extend_from_slice(&v.to_be_bytes());
    }
    fn bool(&mut self, v: bool) {
        self.0.push(u8::from(v));
    }
    fn string(&mut self, s: &str) {
        self.i32(s.len() as i32 + 1);
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
    }
    fn pose(&mut self, p: &Pose2d) {
        self.f64(p.x);
        self.f64(p.y);
        self.f64(p.theta);
    }
}

/// Big-endian reader over one payload.
pub struct Reader<'a> {
    ty: &'static str,
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or(DecodeError::Truncated { ty: self.ty, at: self.bytes.len() })?;
        let out = &self.bytes[self.at..end];
        self.at = end;
        Ok(out)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        Ok(self.take(N)?.try_into().expect("N bytes"))
    }
    fn i64(&mut self) -> Result<i64, DecodeError> {
        Ok(i64::from_be_bytes(self.array()?))
    }
    fn i32(&mut self) -> Result<i32, DecodeError> {
        Ok(i32::from_be_bytes(self.array()?))
    }
    fn f64(&mut self) -> Result<f64, DecodeError> {
        Ok(f64::from_be_bytes(self.array()?))
    }
    fn f32(&mut self) -> Result<f32, DecodeError> {
        Ok(f32::from_be_bytes(self.array()?))
    }
    fn bool(&mut self) -> Result<bool, DecodeError> {
        Ok(self.take(1)?[0] != 0)
    }
    fn string(&mut self, field: &'static str) -> Result<String, DecodeError> {
        let len = self.i32()?;
        let ty = self.ty;
        let bad = |reason: String| DecodeError::Field { ty, field, reason };
        if len < 1 {
            return Err(bad(format!("string length {len} (at least 1: the terminating NUL)")));
        }
        let bytes = self.take(len as usize)?;
        let (text, nul) = bytes.split_at(bytes.len() - 1);
        if nul != [0] {
            return Err(bad("string without its terminating NUL".into()));
        }
        String::from_utf8(text.to_vec()).map_err(|e| bad(format!("not UTF-8: {e}")))
    }
    fn count(&mut self, field: &'static str) -> Result<usize, DecodeError> {
        let n = self.i32()?;
        usize::try_from(n).map_err(|_| DecodeError::Field { ty: self.ty, field, reason: format!("negative count {n}") })
    }
    fn pose(&mut self) -> Result<Pose2d, DecodeError> {
        Ok(Pose2d { x: self.f64()?, y: self.f64()?, theta: self.f64()? })
    }
}

/// A message of `lcm/foresight.lcm`.
pub trait LcmMessage: Sized {
    const SCHEMA: &'static Schema;
    fn encode_fields(&self, w: &mut Writer);
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError>;

    /// Fingerprint, then the fields (what lcm-gen's `encode()` writes).
    fn encode(&self) -> Vec<u8> {
        let mut w = Writer(Vec::with_capacity(64));
        w.0.extend_from_slice(&Self::SCHEMA.fingerprint().to_be_bytes());
        self.encode_fields(&mut w);
        w.0
    }

    /// Checks the fingerprint, decodes, and refuses trailing bytes.
    fn decode(bytes: &[u8]) -> Result<Self, DecodeError> {
        let ty = Self::SCHEMA.name;
        let mut r = Reader { ty, bytes, at: 0 };
        let found = r.i64()? as u64;
        let expected = Self::SCHEMA.fingerprint();
        if found != expected {
            return Err(DecodeError::Fingerprint { ty, expected, found });
        }
        let out = Self::decode_fields(&mut r)?;
        match bytes.len() - r.at {
            0 => Ok(out),
            extra => Err(DecodeError::Trailing { ty, extra }),
        }
    }
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Pose2d {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct RobotState {
    pub utime: i64,
    pub robot_id: String,
    pub pose: Pose2d,
    pub available: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Placement {
    pub utime: i64,
    pub robot_id: String,
    pub target: Pose2d,
    pub expected_distance_m: f64,
    pub person_ids: Vec<String>,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Detection {
    pub utime: i64,
    pub sensor_id: String,
    pub sensor_pose: Pose2d,
    pub person_id: String,
    pub bearing: f64,
    pub range: Option<f64>,
    pub body_yaw: Option<f64>,
    pub confidence: f32,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct RangeReading {
    pub utime: i64,
    pub sensor_id: String,
    pub sensor_pose: Pose2d,
    pub person_id: String,
    pub bearing: f64,
    pub range: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct Interaction {
    pub utime: i64,
    pub sensor_id: String,
    pub person_id: String,
    pub object_id: String,
    pub object_class: String,
    pub position: Pose2d,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RegionProbability {
    pub region_id: i32,
    pub probability: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct GoalBelief {
    pub utime: i64,
    pub person_id: String,
    pub person_pose: Pose2d,
    pub last_region_id: Option<i32>,
    pub regions: Vec<RegionProbability>,
}

impl LcmMessage for RobotState {
    const SCHEMA: &'static Schema = &ROBOT_STATE;
    fn encode_fields(&self, w: &mut Writer) {
        w.i64(self.utime);
        w.string(&self.robot_id);
        w.pose(&self.pose);
        w.bool(self.available);
    }
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError> {
        Ok(Self { utime: r.i64()?, robot_id: r.string("robot_id")?, pose: r.pose()?, available: r.bool()? })
    }
}

impl LcmMessage for Placement {
    const SCHEMA: &'static Schema = &PLACEMENT;
    fn encode_fields(&self, w: &mut Writer) {
        w.i64(self.utime);
        w.string(&self.robot_id);
        w.pose(&self.target);
        w.f64(self.expected_distance_m);
        w.i32(self.person_ids.len() as i32);
        for id in &self.person_ids {
            w.string(id);
        }
    }
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError> {
        let (utime, robot_id, target, expected_distance_m) = (r.i64()?, r.string("robot_id")?, r.pose()?, r.f64()?);
        let n = r.count("num_people")?;
        let person_ids = (0..n).map(|_| r.string("person_ids")).collect::<Result<_, _>>()?;
        Ok(Self { utime, robot_id, target, expected_distance_m, person_ids })
    }
}

impl LcmMessage for Detection {
    const SCHEMA: &'static Schema = &DETECTION;
    fn encode_fields(&self, w: &mut Writer) {
        w.i64(self.utime);
        w.string(&self.sensor_id);
        w.pose(&self.sensor_pose);
        w.string(&self.person_id);
        w.f64(self.bearing);
        w.bool(self.range.is_some());
        w.f64(self.range.unwrap_or(0.0));
        w.bool(self.body_yaw.is_some());
        w.f64(self.body_yaw.unwrap_or(0.0));
        w.f32(self.confidence);
    }
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError> {
        let (utime, sensor_id, sensor_pose, person_id, bearing) =
            (r.i64()?, r.string("sensor_id")?, r.pose()?, r.string("person_id")?, r.f64()?);
        let (has_range, range) = (r.bool()?, r.f64()?);
        let (has_body_yaw, body_yaw) = (r.bool()?, r.f64()?);
        Ok(Self {
            utime,
            sensor_id,
            sensor_pose,
            person_id,
            bearing,
            range: has_range.then_some(range),
            body_yaw: has_body_yaw.then_some(body_yaw),
            confidence: r.f32()?,
        })
    }
}

impl LcmMessage for RangeReading {
    const SCHEMA: &'static Schema = &RANGE_READING;
    fn encode_fields(&self, w: &mut Writer) {
        w.i64(self.utime);
        w.string(&self.sensor_id);
        w.pose(&self.sensor_pose);
        w.string(&self.person_id);
        w.f64(self.bearing);
        w.f64(self.range);
    }
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError> {
        Ok(Self {
            utime: r.i64()?,
            sensor_id: r.string("sensor_id")?,
            sensor_pose: r.pose()?,
            person_id: r.string("person_id")?,
            bearing: r.f64()?,
            range: r.f64()?,
        })
    }
}

impl LcmMessage for Interaction {
    const SCHEMA: &'static Schema = &INTERACTION;
    fn encode_fields(&self, w: &mut Writer) {
        w.i64(self.utime);
        w.string(&self.sensor_id);
        w.string(&self.person_id);
        w.string(&self.object_id);
        w.string(&self.object_class);
        w.pose(&self.position);
    }
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError> {
        Ok(Self {
            utime: r.i64()?,
            sensor_id: r.string("sensor_id")?,
            person_id: r.string("person_id")?,
            object_id: r.string("object_id")?,
            object_class: r.string("object_class")?,
            position: r.pose()?,
        })
    }
}

impl LcmMessage for GoalBelief {
    const SCHEMA: &'static Schema = &GOAL_BELIEF;
    fn encode_fields(&self, w: &mut Writer) {
        w.i64(self.utime);
        w.string(&self.person_id);
        w.pose(&self.person_pose);
        w.bool(self.last_region_id.is_some());
        w.i32(self.last_region_id.unwrap_or(0));
        w.i32(self.regions.len() as i32);
        for r in &self.regions {
            w.i32(r.region_id);
            w.f64(r.probability);
        }
    }
    fn decode_fields(r: &mut Reader<'_>) -> Result<Self, DecodeError> {
        let (utime, person_id, person_pose) = (r.i64()?, r.string("person_id")?, r.pose()?);
        let (has_last, last) = (r.bool()?, r.i32()?);
        let n = r.count("num_regions")?;
        let regions = (0..n)
            .map(|_| Ok(RegionProbability { region_id: r.i32()?, probability: r.f64()? }))
            .collect::<Result<_, DecodeError>>()?;
        Ok(Self { utime, person_id, person_pose, last_region_id: has_last.then_some(last), regions })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_base_hash_of_placement_is_lcm_gens() {
        // Printed by lcm-gen 1.5 into the generated placement_t.py for lcm/foresight.lcm.
        assert_eq!(PLACEMENT.base_hash(), 0x77b3_f0f2_af65_d8a0);
    }

    #[test]
    fn a_message_round_trips_and_a_wrong_or_short_one_is_refused() {
        let p = Placement {
            utime: 1_700_000_000_123_456,
            robot_id: "r1".into(),
            target: Pose2d { x: 1.5, y: -2.0, theta: 0.25 },
            expected_distance_m: 3.0,
            person_ids: vec!["p1".into(), "p2".into()],
        };
        let bytes = p.encode();
        // fingerprint 8 + utime 8 + "r1" 4+3 + pose 24 + distance 8 + count 4 + 2 × (4+3)
        assert_eq!(bytes.len(), 8 + 8 + 7 + 24 + 8 + 4 + 14);
        assert_eq!(Placement::decode(&bytes).unwrap(), p);
        assert!(matches!(RobotState::decode(&bytes), Err(DecodeError::Fingerprint { .. })));
        for cut in 0..bytes.len() {
            assert!(Placement::decode(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut longer = bytes.clone();
        longer.push(0);
        assert_eq!(Placement::decode(&longer), Err(DecodeError::Trailing { ty: "placement_t", extra: 1 }));
        // A negative count is an error, not a huge allocation.
        let mut bad = bytes.clone();
        let at = 8 + 8 + 7 + 24 + 8;
        bad[at..at + 4].copy_from_slice(&(-1i32).to_be_bytes());
        assert!(matches!(Placement::decode(&bad), Err(DecodeError::Field { field: "num_people", .. })));
    }
}
