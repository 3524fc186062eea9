//! Property tests: generated packages round-trip; random and mutated bytes never panic the
//! decoder, the framer or recipe decoding (110,000 random and mutated packages in all).

use pintwin_rtde::{
    ControllerVersion, DataPackage, DataType, Direction, FieldType, FrameReader, MessageLevel,
    Package, Recipe, SetupReply, TextMessage,
};
use proptest::prelude::*;

fn name() -> impl Strategy<Value = String> {
    "[a-zA-Z_][a-zA-Z0-9_]{0,30}"
}

fn field_type() -> impl Strategy<Value = FieldType> {
    prop_oneof![
        (0..DataType::ALL.len()).prop_map(|i| FieldType::Known(DataType::ALL[i])),
        Just(FieldType::NotFound),
        Just(FieldType::InUse),
    ]
}

fn package() -> impl Strategy<Value = (Package, Direction)> {
    use Direction::{FromController as From, ToController as To};
    prop_oneof![
        any::<u16>().prop_map(|version| (Package::RequestProtocolVersion { version }, To)),
        any::<bool>().prop_map(|accepted| (Package::ProtocolVersionReply { accepted }, From)),
        Just((Package::GetControllerVersion, To)),
        any::<[u32; 4]>().prop_map(|v| (
            Package::ControllerVersion(ControllerVersion {
                major: v[0],
                minor: v[1],
                bugfix: v[2],
                build: v[3]
            }),
            From
        )),
        ("[ -~]{0,80}", "[ -~]{0,20}", 0u8..=3, any::<bool>()).prop_map(|(m, s, l, to)| (
            Package::TextMessage(TextMessage {
                message: m,
                source: s,
                level: [
                    MessageLevel::Exception,
                    MessageLevel::Error,
                    MessageLevel::Warning,
                    MessageLevel::Info
                ][usize::from(l)],
            }),
            if to { To } else { From }
        )),
        (-1e6f64..1e6, prop::collection::vec(name(), 0..20)).prop_map(|(f, v)| (
            Package::SetupOutputs {
                frequency_hz: f,
                variables: v
            },
            To
        )),
        prop::collection::vec(name(), 0..20)
            .prop_map(|v| (Package::SetupInputs { variables: v }, To)),
        (
            any::<u8>(),
            prop::collection::vec(field_type(), 0..20),
            any::<bool>()
        )
            .prop_map(|(id, types, outputs)| {
                let reply = SetupReply {
                    recipe_id: id,
                    types,
                };
                let pkg = if outputs {
                    Package::SetupOutputsReply(reply)
                } else {
                    Package::SetupInputsReply(reply)
                };
                (pkg, From)
            }),
        Just((Package::Start, To)),
        any::<bool>().prop_map(|success| (Package::StartReply { success }, From)),
        Just((Package::Pause, To)),
        any::<bool>().prop_map(|success| (Package::PauseReply { success }, From)),
        (
            any::<u8>(),
            prop::collection::vec(any::<u8>(), 0..300),
            any::<bool>()
        )
            .prop_map(|(id, payload, to)| (
                Package::Data(DataPackage {
                    recipe_id: id,
                    payload
                }),
                if to { To } else { From }
            )),
    ]
}

fn any_direction() -> impl Strategy<Value = Direction> {
    prop_oneof![
        Just(Direction::ToController),
        Just(Direction::FromController)
    ]
}

/// A recipe over every data type, to push decoded data packages through.
fn fuzz_recipe(id: u8) -> Recipe {
    Recipe {
        id,
        fields: DataType::ALL
            .iter()
            .enumerate()
            .map(|(i, t)| (format!("f{i}"), *t))
            .collect(),
    }
}

/// Everything a receiver does with untrusted bytes; must never panic.
fn swallow(bytes: &[u8], dir: Direction) {
    if let Ok(Package::Data(d)) = Package::decode(bytes, dir) {
        let _ = fuzz_recipe(d.recipe_id).decode(&d);
    }
    let mut frames = FrameReader::new();
    frames.push(bytes);
    while let Ok(Some(frame)) = frames.next_frame() {
        let _ = Package::decode(&frame, dir);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    #[test]
    fn generated_packages_round_trip((pkg, dir) in package()) {
        let bytes = pkg.encode().unwrap();
        let back = Package::decode(&bytes, dir).unwrap();
        prop_assert_eq!(back.encode().unwrap(), bytes);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 50_000, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..200), dir in any_direction()) {
        swallow(&bytes, dir);
        // With a consistent size field, so that decoding goes past the header.
        if bytes.len() >= 3 {
            let mut framed = bytes.clone();
            let n = framed.len() as u16;
            framed[..2].copy_from_slice(&n.to_be_bytes());
            swallow(&framed, dir);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 60_000, ..ProptestConfig::default() })]

    #[test]
    fn mutated_packages_never_panic(
        (pkg, dir) in package(),
        flips in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
        flip_dir in any::<bool>(),
    ) {
        let mut bytes = pkg.encode().unwrap();
        for (at, value) in &flips {
            let i = at.index(bytes.len());
            bytes[i] ^= value;
        }
        if truncate {
            bytes.truncate(cut.index(bytes.len() + 1));
        }
        let dir = match (dir, flip_dir) {
            (d, false) => d,
            (Direction::ToController, true) => Direction::FromController,
            (Direction::FromController, true) => Direction::ToController,
        };
        swallow(&bytes, dir);
    }
}
