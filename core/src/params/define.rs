//! `define_params!`: the macro that turns the one parameter table (in
//! `params/mod.rs`) into everything that names the parameters, so a new
//! parameter is one row there (a new mode also brings its enum, with its
//! [`ChoiceValue`](super::ChoiceValue) impl):
//!
//! - [`Params`](super::Params) with its doc comments (hence the JSON
//!   schema's descriptions) and its [`Default`], the paper's values;
//! - [`PARAM_NAMES`](super::PARAM_NAMES), in table order (DESIGN §6);
//! - [`ParamsPatch`](super::ParamsPatch), one optional field per row, and
//!   the per-field half of its `Deserialize` (`params/patch_de.rs` holds the
//!   rest), so each row's `null` rule names that row;
//! - [`Params::patched`](super::Params::patched);
//! - [`NUMERIC_PARAMS`](super::NUMERIC_PARAMS) from the `number` rows (sign,
//!   envelope, reasons, accessors) and [`CHOICE_PARAMS`](super::CHOICE_PARAMS)
//!   from the `choice` rows (a bool or an enum, [`ChoiceValue`](super::ChoiceValue)).
//!
//! A row is
//!
//! ```text
//! /// Doc comment (the field's, the schema's description).
//! name: f64 = DEFAULT => number {
//!     "symbol", "unit", Positive | Negative,
//!     min MIN: "why not lower",
//!     max MAX: "why not higher",
//! },
//! /// Doc comment.
//! name: bool | SomeEnum = DEFAULT => choice,
//! ```
//!
//! The unit is `""` for a pure number. The `number` and `choice` lists are
//! built by munching the rows one at a time (`@numeric`, `@choice`), the
//! way `macro_rules!` filters a list.

/// A bound's rule text: "must be at least 1.0 kg (why)", no unit for a pure
/// number. The unit comes as a token tree so `""` can be matched.
macro_rules! bound_rule {
    ($word:literal, $bound:literal, "", $why:literal) => {
        concat!("must be ", $word, " ", stringify!($bound), " (", $why, ")")
    };
    ($word:literal, $bound:literal, $unit:tt, $why:literal) => {
        concat!(
            "must be ",
            $word,
            " ",
            stringify!($bound),
            " ",
            $unit,
            " (",
            $why,
            ")"
        )
    };
}

/// See the module documentation.
macro_rules! define_params {
    // NUMERIC_PARAMS: the `number` rows, in table order.
    (@numeric [$($acc:tt)*]) => {
        /// Every numeric parameter of DESIGN §6, in its order, with its
        /// envelope: the `number` rows of the parameter table.
        pub const NUMERIC_PARAMS: &[$crate::params::NumericParam] = &[$($acc)*];
    };
    (@numeric [$($acc:tt)*]
        $name:ident number {
            $symbol:literal, $unit:tt, $sign:ident,
            min $min:literal: $min_why:literal,
            max $max:literal: $max_why:literal $(,)?
        };
        $($rest:tt)*
    ) => {
        define_params!(@numeric [$($acc)*
            $crate::params::NumericParam {
                name: stringify!($name),
                symbol: $symbol,
                unit: $unit,
                sign: $crate::params::Sign::$sign,
                min: $min,
                max: $max,
                min_why: $min_why,
                max_why: $max_why,
                min_rule: bound_rule!("at least", $min, $unit, $min_why),
                max_rule: bound_rule!("at most", $max, $unit, $max_why),
                get: |p| p.$name,
                set: |p, v| p.$name = v,
                in_patch: |patch| patch.$name,
                put: |patch, v| patch.$name = Some(v),
            },
        ] $($rest)*);
    };
    (@numeric [$($acc:tt)*] $name:ident choice; $($rest:tt)*) => {
        define_params!(@numeric [$($acc)*] $($rest)*);
    };

    // CHOICE_PARAMS: the `choice` rows, in table order.
    (@choice [$($acc:tt)*]) => {
        /// Every parameter of DESIGN §6 that is not a number (a flag or a
        /// mode), in its order: the `choice` rows of the parameter table.
        pub const CHOICE_PARAMS: &[$crate::params::ChoiceParam] = &[$($acc)*];
    };
    (@choice [$($acc:tt)*] $name:ident: $ty:ty => choice; $($rest:tt)*) => {
        define_params!(@choice [$($acc)*
            $crate::params::ChoiceParam {
                name: stringify!($name),
                labels: <$ty as $crate::params::ChoiceValue>::LABELS,
                get: |p| $crate::params::choice::index_of(p.$name),
                in_patch: |patch| patch.$name.map($crate::params::choice::index_of),
                put: |patch, i| {
                    patch.$name = <$ty as $crate::params::ChoiceValue>::ALL.get(i).copied();
                },
            },
        ] $($rest)*);
    };
    (@choice [$($acc:tt)*] $name:ident: $ty:ty => number; $($rest:tt)*) => {
        define_params!(@choice [$($acc)*] $($rest)*);
    };

    // The table.
    (
        $(
            $(#[doc = $doc:literal])*
            $name:ident: $ty:ty = $default:expr => $kind:ident $({ $($spec:tt)* })?
        ),* $(,)?
    ) => {
        /// Every controller parameter, in SI units (DESIGN §3, §6).
        #[derive(
            Debug, Clone, Copy, PartialEq,
            ::serde::Serialize, ::serde::Deserialize, ::schemars::JsonSchema,
        )]
        #[serde(deny_unknown_fields, default)]
        #[schemars(transform = crate::params::envelope::publish_in_schema)]
        pub struct Params {
            $(
                $(#[doc = $doc])*
                pub $name: $ty,
            )*
        }

        impl Default for Params {
            /// The paper's §V values (DESIGN §3).
            fn default() -> Self {
                Self { $($name: $default,)* }
            }
        }

        /// Every parameter name of DESIGN §6, in its order (the JSON keys of
        /// [`Params`]).
        pub const PARAM_NAMES: [&str; [$(stringify!($name)),*].len()] = [$(stringify!($name)),*];

        /// A partial update: every field optional, unknown fields refused. Used by
        /// parameter files, `PATCH /api/params`, `tandem.toml`'s `[params]` and
        /// experiment runs.
        ///
        /// A numeric field given as `null` is not "absent": it reads as NaN, so
        /// validation refuses it naming the field ([`FINITE_RULE`], a 422 from the
        /// server). A browser's `JSON.stringify(NaN)` is `null`, and serde_json
        /// writes a NaN as `null` too, so both directions agree. Only a key left
        /// out is `None`.
        #[derive(Debug, Clone, Copy, Default, PartialEq, ::serde::Serialize, ::schemars::JsonSchema)]
        #[serde(deny_unknown_fields)]
        #[schemars(transform = crate::params::envelope::publish_in_schema)]
        pub struct ParamsPatch {
            $(
                $(#[doc = $doc])*
                #[serde(default, skip_serializing_if = "Option::is_none")]
                pub $name: Option<$ty>,
            )*
        }

        impl Params {
            /// The parameters with `patch` laid over them, not validated.
            #[must_use]
            pub fn patched(&self, patch: &ParamsPatch) -> Self {
                let mut p = *self;
                $(
                    if let Some(v) = patch.$name {
                        p.$name = v;
                    }
                )*
                p
            }
        }

        impl ParamsPatch {
            /// Reads the value of the key `name` (one of [`PARAM_NAMES`])
            /// into its field: a key given twice is refused, as serde's
            /// derive does, and each row's `null` rule is applied
            /// ([`PatchValue`](super::patch_de::PatchValue)).
            fn read_value<'de, A: ::serde::de::MapAccess<'de>>(
                &mut self,
                name: &'static str,
                map: &mut A,
            ) -> Result<(), A::Error> {
                use ::serde::de::Error as _;
                match name {
                    $(
                        stringify!($name) => {
                            if self.$name.is_some() {
                                return Err(A::Error::duplicate_field(stringify!($name)));
                            }
                            self.$name = Some(map.next_value_seed(
                                $crate::params::patch_de::Slot::<$ty>::new(stringify!($name)),
                            )?);
                        }
                    )*
                    _ => return Err(A::Error::unknown_field(name, &PARAM_NAMES)),
                }
                Ok(())
            }

            /// Reads a patch written as a sequence, one element per field
            /// in table order; the missing tail is absent.
            fn read_seq<'de, A: ::serde::de::SeqAccess<'de>>(
                seq: &mut A,
            ) -> Result<Self, A::Error> {
                let mut patch = Self::default();
                $(
                    patch.$name = seq.next_element_seed(
                        $crate::params::patch_de::Slot::<$ty>::new(stringify!($name)),
                    )?;
                )*
                Ok(patch)
            }
        }

        define_params!(@numeric [] $($name $kind $({ $($spec)* })?;)*);
        define_params!(@choice [] $($name: $ty => $kind;)*);
    };
}
