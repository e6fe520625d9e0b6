use super::schema::{parse, Error};
use super::*;

/// The generated types of `src/types/fixture.lcm`.
mod fixture {
    use super::super::*;
    include!(concat!(env!("OUT_DIR"), "/lcm_fixture.rs"));
}
use fixture::{Point, Sample, Tree, Wide};

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn every_fingerprint_is_lcm_gens() {
    // Printed by lcm-gen 1.5.3's Python code for lcm/foresight.lcm
    // (`_get_packed_fingerprint()` of each generated class).
    let lcm_gen = [
        ("pose2d_t", 0xe923_820e_9820_8b26),
        ("robot_state_t", 0x2811_557b_31ac_c0bb),
        ("placement_t", 0x42aa_19e8_6bab_cbcb),
        ("detection_t", 0xc3f1_a7fd_036c_6e27),
        ("range_reading_t", 0x478f_2f5a_b713_7a01),
        ("interaction_t", 0xa904_e509_181e_a804),
        ("region_probability_t", 0xf788_d693_c593_f328),
        ("goal_belief_t", 0x795d_75af_398f_ac1c),
    ];
    assert_eq!(ALL, lcm_gen);
    assert_eq!((Placement::NAME, Placement::FINGERPRINT), lcm_gen[2]);
}

#[test]
fn a_hand_written_snippet_has_lcm_gens_fingerprint() {
    // placement_t and pose2d_t of lcm/foresight.lcm, laid out and commented otherwise:
    // neither layout nor comments nor the package enter the fingerprint.
    let snippet = "package elsewhere;  // another package\n\
        struct placement_t { int64_t utime; string robot_id; pose2d_t target;\n\
        double expected_distance_m; int32_t num_people; string person_ids [ num_people ] ;\n\
        string level; }\n\
        struct pose2d_t {\n    double x;\n    double y;\n    double theta;\n}\n";
    let file = parse(snippet).unwrap();
    let placement = file.get("placement_t").unwrap();
    // Printed by lcm-gen 1.5.3 into the generated placement_t.py for lcm/foresight.lcm.
    assert_eq!(placement.base_hash(), 0xb831_8ae5_9db5_5abf);
    assert_eq!(file.fingerprint(placement), 0x42aa_19e8_6bab_cbcb);
    assert_eq!(file.fingerprint(file.get("pose2d_t").unwrap()), Pose2d::FINGERPRINT);
    // A member renamed is another type.
    let renamed = parse(&snippet.replace("double y;", "double why;")).unwrap();
    assert_ne!(renamed.fingerprint(renamed.get("placement_t").unwrap()), Placement::FINGERPRINT);
}

#[test]
fn the_parser_refuses_what_it_does_not_read_and_names_the_line() {
    let cases: [(&str, usize, &str); 16] = [
        ("package p;\nstruct a_t {\n  int32_t x;\n  int32 y;\n}\n", 4, "unknown type `int32`"),
        ("struct a_t {\n  /* no */\n}", 2, "block comments"),
        ("package p;\n\nenum e_t { A = 1 }", 3, "expected `struct`, found `enum`"),
        ("struct a_t {\n  other.b_t b;\n}", 2, "types of other packages"),
        ("struct a_t {\n  double x, y;\n}", 2, "one member per declaration"),
        ("struct a_t {\n  double x\n}", 3, "expected `;`, found `}`"),
        ("struct a_t {\n  double v[n];\n  int32_t n;\n}", 2, "not a member declared before it"),
        ("struct a_t {\n  double n;\n  double v[n];\n}", 3, "is not an integer"),
        ("struct a_t {\n  int32_t n;\n  double v[3][n];\n}", 3, "only first"),
        ("struct a_t { int32_t n;\n  double a[n];\n  double b[n]; }", 3, "one array per size member"),
        ("struct a_t {\n  double v[0];\n}", 2, "a positive decimal number"),
        ("struct a_t {\n  b_t b;\n}\nstruct b_t {\n  a_t a[2];\n}", 5, "holds itself"),
        ("struct a_t {\n  double x;\n  int8_t x;\n}", 3, "declared twice"),
        ("struct a_t {\n  const int8_t X = 300;\n}", 2, "not a value of type `int8_t`"),
        ("struct a_t {\n  double x; #\n}", 2, "unexpected character `#`"),
        ("struct a_t {\n  double x;\n", 2, "found the end of the file"),
    ];
    for (text, line, message) in cases {
        let e: Error = parse(text).expect_err(text);
        assert_eq!(e.line, line, "{text:?}: {e}");
        assert!(e.message.contains(message), "{text:?}: {e}");
        assert!(e.to_string().starts_with(&format!("line {line}: ")));
    }
}

#[test]
fn a_message_round_trips_and_a_wrong_or_short_one_is_refused() {
    let p = Placement {
        utime: 1_700_000_000_123_456,
        robot_id: "r1".into(),
        target: Pose2d { x: 1.5, y: -2.0, theta: 0.25 },
        expected_distance_m: 3.0,
        person_ids: vec!["p1".into(), "p2".into()],
        level: "L1".into(),
    };
    let bytes = p.encode();
    // fingerprint 8 + utime 8 + "r1" 4+3 + pose 24 + distance 8 + count 4 + 2 × (4+3) + "L1" 4+3
    assert_eq!(bytes.len(), 8 + 8 + 7 + 24 + 8 + 4 + 14 + 7);
    // Encoded by lcm-gen 1.5.3's Python code for lcm/foresight.lcm, with the same values.
    let python =
        "42aa19e86babcbcb00060a2418202240000000037231003ff8000000000000c0000000000000003fd000000000000040080000\
        00000000000000020000000370310000000003703200000000034c3100";
    assert_eq!(hex(&bytes), python);
    assert_eq!(bytes[..8], Placement::FINGERPRINT.to_be_bytes());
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
    // A string without its NUL names its member.
    let mut unterminated = bytes;
    unterminated[8 + 8 + 6] = b'x';
    assert!(matches!(Placement::decode(&unterminated), Err(DecodeError::Field { field: "robot_id", .. })));
}

fn point(x: f32, y: f32) -> Point {
    Point { x, y }
}

#[test]
fn every_construct_of_the_mapping_encodes_as_lcm_gen_does() {
    // Encoded by lcm-gen 1.5.3's Python code for src/types/fixture.lcm, with the same values.
    let sample = Sample {
        small: -5,
        medium: -300,
        ratio: 0.25,
        raw: [1, 2, 0xfe, 0xff],
        data: b"abc".to_vec(),
        flags: [true, false],
        grid: [[1.0, 2.0, 3.0], [-4.0, 0.5, 6.0]],
        cells: vec![[point(1.0, 2.0), point(3.0, 4.0)], [point(-1.0, 0.5), point(0.0, 0.0)]],
        label_text: Some("hé".into()),
        names: vec!["a".into(), String::new()],
        origin: point(7.0, 8.0),
        count: -1,
    };
    let python = "17f195738cc5badbfbfed43e8000000102feff000361626301003ff00000000000004000000000000000\
        4008000000000000c0100000000000003fe00000000000004018000000000000000000000000000\
        23f800000400000004040000040800000bf8000003f00000000000000000000000100000004\
        68c3a90002000000026100000000010040e0000041000000ffffffff";
    assert_eq!(hex(&sample.encode()), python);
    assert_eq!(Sample::decode(&sample.encode()).unwrap(), sample);
    // `None`: the flag false and a zero (empty) string.
    // (Python's default leaves the fixed `byte raw[4]` empty: set to four zeros there.)
    let empty = "17f195738cc5badb0000000000000000000000000000000000000000000000000000000000000000\
        00000000000000000000000000000000000000000000000000000000000000000000000000000000\
        000000010000000000000000000000000000";
    assert_eq!(hex(&Sample::default().encode()), empty);
    assert_eq!(Sample::decode(&Sample::default().encode()).unwrap(), Sample::default());

    let wide = Wide { values: std::array::from_fn(|i| i as i8 - 16) };
    assert_eq!(
        hex(&wide.encode()),
        "22da5182262bd342f0f1f2f3f4f5f6f7f8f9fafbfcfdfeff000102030405060708090a0b0c0d0e0f10"
    );
    assert_eq!(Wide::default().values, [0; 33]);
    let tree = Tree { r#type: "root".into(), children: vec![Tree { r#type: "leaf".into(), children: vec![] }] };
    assert_eq!(hex(&tree.encode()), "8117511c4389e6cd00000005726f6f740000000001000000056c6561660000000000");
    assert_eq!(Tree::decode(&tree.encode()).unwrap(), tree);

    // lcm-gen's fingerprints, a type holding itself included (counted 0 on the cycle).
    let lcm_gen = [
        ("sample_t", 0x17f1_9573_8cc5_badb),
        ("point_t", 0xf85b_0f75_59ad_0dc6),
        ("wide_t", 0x22da_5182_262b_d342),
        ("tree_t", 0x8117_511c_4389_e6cd),
    ];
    assert_eq!(fixture::ALL, lcm_gen);
    assert_eq!((Sample::LIMIT, Sample::SCALE, Sample::OFFSET), (3, 0.5, -2.0));
}
