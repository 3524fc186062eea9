//! Round trips of every package type (both directions) and every data type.

use pintwin_rtde::{
    ControllerVersion, DataPackage, DataType, Direction, FieldType, MessageLevel, Package, Recipe,
    RtdeError, SetupReply, TextMessage, Value,
};

/// One package of every type and direction.
pub(crate) fn every_package() -> Vec<(Package, Direction)> {
    use Direction::{FromController as From, ToController as To};
    vec![
        (Package::RequestProtocolVersion { version: 2 }, To),
        (Package::ProtocolVersionReply { accepted: true }, From),
        (Package::ProtocolVersionReply { accepted: false }, From),
        (Package::GetControllerVersion, To),
        (
            Package::ControllerVersion(ControllerVersion {
                major: 5,
                minor: 15,
                bugfix: 2,
                build: 123_456,
            }),
            From,
        ),
        (
            Package::TextMessage(TextMessage {
                message: "Protective stop: C153A0".into(),
                source: "Controller".into(),
                level: MessageLevel::Warning,
            }),
            From,
        ),
        (
            Package::TextMessage(TextMessage {
                message: String::new(),
                source: "ü".into(),
                level: MessageLevel::Other(9),
            }),
            To,
        ),
        (
            Package::SetupOutputs {
                frequency_hz: 500.0,
                variables: vec!["timestamp".into(), "actual_q".into()],
            },
            To,
        ),
        (
            Package::SetupOutputsReply(SetupReply {
                recipe_id: 1,
                types: vec![FieldType::Known(DataType::Double), FieldType::NotFound],
            }),
            From,
        ),
        (
            Package::SetupInputs {
                variables: vec!["input_int_register_24".into()],
            },
            To,
        ),
        (
            Package::SetupInputsReply(SetupReply {
                recipe_id: 2,
                types: vec![FieldType::Known(DataType::Int32), FieldType::InUse],
            }),
            From,
        ),
        (Package::Start, To),
        (Package::StartReply { success: true }, From),
        (Package::Pause, To),
        (Package::PauseReply { success: false }, From),
        (
            Package::Data(DataPackage {
                recipe_id: 7,
                payload: vec![1, 2, 3, 4],
            }),
            To,
        ),
        (
            Package::Data(DataPackage {
                recipe_id: 1,
                payload: Vec::new(),
            }),
            From,
        ),
    ]
}

#[test]
fn every_package_type_round_trips() {
    let mut codes = std::collections::BTreeSet::new();
    for (pkg, dir) in every_package() {
        let bytes = pkg.encode().unwrap();
        assert_eq!(
            usize::from(u16::from_be_bytes([bytes[0], bytes[1]])),
            bytes.len()
        );
        assert_eq!(bytes[2], pkg.code());
        assert_eq!(Package::decode(&bytes, dir).unwrap(), pkg, "{pkg:?}");
        if let Some(d) = pkg.direction() {
            assert_eq!(d, dir);
        }
        codes.insert(pkg.code());
    }
    assert_eq!(codes, b"VvMUOISP".iter().copied().collect());
}

#[test]
fn every_data_type_round_trips_through_a_recipe() {
    let values = [
        Value::Bool(true),
        Value::Uint8(200),
        Value::Uint32(4_000_000_000),
        Value::Uint64(u64::MAX - 5),
        Value::Int32(-123_456),
        Value::Double(-0.1),
        Value::Vector3d([1.0, -2.5, f64::MIN_POSITIVE]),
        Value::Vector6d([0.1, 0.2, 0.3, -0.4, 1e300, -0.0]),
        Value::Vector6Int32([i32::MIN, -1, 0, 1, 2, i32::MAX]),
        Value::Vector6Uint32([0, 1, 2, 3, 4, u32::MAX]),
    ];
    let recipe = Recipe {
        id: 9,
        fields: values
            .iter()
            .enumerate()
            .map(|(i, v)| (format!("f{i}"), v.data_type()))
            .collect(),
    };
    let covered: std::collections::HashSet<_> = values.iter().map(Value::data_type).collect();
    assert_eq!(covered.len(), DataType::ALL.len());
    let pkg = Package::Data(recipe.encode(&values).unwrap());
    let bytes = pkg.encode().unwrap();
    let Package::Data(back) = Package::decode(&bytes, Direction::FromController).unwrap() else {
        panic!("not a data package");
    };
    let decoded = recipe.decode(&back).unwrap();
    assert!(decoded.iter().zip(&values).all(|(a, b)| a.same_bits(b)));
}

#[test]
fn malformed_packages_are_typed_errors() {
    // Reply in the request direction: a 1-byte reply parsed as a u16 version is truncated.
    assert!(matches!(
        Package::decode(&[0, 4, b'V', 1], Direction::ToController),
        Err(RtdeError::Truncated { .. })
    ));
    assert!(matches!(
        Package::decode(&[0, 4, b'S', 7], Direction::FromController),
        Err(RtdeError::BadBool { value: 7 })
    ));
    let mut bad_utf8 = vec![0, 0, b'I', 0xff, 0xfe];
    bad_utf8[1] = 5;
    assert!(matches!(
        Package::decode(&bad_utf8, Direction::ToController),
        Err(RtdeError::BadUtf8 { .. })
    ));
    let long = TextMessage {
        message: "x".repeat(256),
        source: String::new(),
        level: MessageLevel::Info,
    };
    assert!(matches!(
        Package::TextMessage(long).encode(),
        Err(RtdeError::TooLong { .. })
    ));
    let comma = Package::SetupInputs {
        variables: vec!["a,b".into()],
    };
    assert!(matches!(
        comma.encode(),
        Err(RtdeError::BadVariableName { .. })
    ));
    let huge = Package::Data(DataPackage {
        recipe_id: 1,
        payload: vec![0; 70_000],
    });
    assert!(matches!(huge.encode(), Err(RtdeError::TooLong { .. })));
}
