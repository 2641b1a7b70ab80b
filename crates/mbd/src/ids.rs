//! Typed indices into a [`crate::Model`]. They are plain `usize` newtypes so a
//! body index can never be passed where an element index is expected.

macro_rules! typed_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub(crate) usize);

        impl $name {
            /// Position of the item in the model's list of items of this kind.
            pub fn index(self) -> usize {
                self.0
            }
        }
    };
}

typed_id!(
    /// A body (a set of generalized coordinates with inertia).
    BodyId
);
typed_id!(
    /// A body-fixed point where force elements attach.
    PointId
);
typed_id!(
    /// A force element.
    ElementId
);
typed_id!(
    /// A road track (a profile along the station x).
    TrackId
);
typed_id!(
    /// A road contact: a station that travels along one track at the model speed.
    ContactId
);
typed_id!(
    /// A commanded element's command (a semi-active valve or a force actuator).
    CommandId
);
