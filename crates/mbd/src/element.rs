//! Force elements: *where* a force acts (geometry) paired with *what* it
//! computes (a [`ForceLaw`](crate::ForceLaw)).
//!
//! An element's extension is a linear combination of anchor heights,
//! `e = Σ cᵢ·z(anchorᵢ) − e_ref`, so a strut (`z_body_point − z_wheel`), a tire
//! (`z_wheel − z_road`) and an anti-roll bar (the difference of the left and
//! right suspension deflections) are the same code. Its generalized force is
//! `Q = f · ∂e/∂q`, acting along every anchor's Jacobian row.

use crate::ids::{ContactId, PointId};

/// One end of a force element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Anchor {
    /// A body-fixed point.
    Point(PointId),
    /// A road contact (the road height under a moving station).
    Road(ContactId),
    /// The fixed ground, `z = 0`.
    Ground,
}

impl From<PointId> for Anchor {
    fn from(p: PointId) -> Self {
        Anchor::Point(p)
    }
}

impl From<ContactId> for Anchor {
    fn from(c: ContactId) -> Self {
        Anchor::Road(c)
    }
}

/// A linear combination of anchor heights: the element's extension.
#[derive(Clone, Debug, PartialEq)]
pub struct Measure {
    pub(crate) terms: Vec<(Anchor, f64)>,
}

impl Measure {
    /// `z(upper) − z(lower)`: extension of a strut, a tire or a seat cushion.
    pub fn between(upper: impl Into<Anchor>, lower: impl Into<Anchor>) -> Self {
        Measure { terms: vec![(upper.into(), 1.0), (lower.into(), -1.0)] }
    }

    /// `self − other`: e.g. left minus right suspension deflection (an anti-roll bar).
    pub fn minus(mut self, other: &Measure) -> Self {
        self.terms.extend(other.terms.iter().map(|&(a, c)| (a, -c)));
        self
    }

    /// A free combination `Σ cᵢ·z(anchorᵢ)`.
    pub fn combination(terms: Vec<(Anchor, f64)>) -> Self {
        Measure { terms }
    }

    /// The terms.
    pub fn terms(&self) -> &[(Anchor, f64)] {
        &self.terms
    }
}

/// Where an element's extension is measured from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Origin {
    /// From the free configuration (all coordinates zero): the law's zero is the
    /// element's free length, and its static preload comes out of the equilibrium.
    #[default]
    Free,
    /// From static equilibrium: the law must exert no force there (a bump stop
    /// whose gap is given "beyond static"). The equilibrium is solved without it.
    Static,
    /// From an installed length that the static solve finds: the element's offset is
    /// an unknown of the design-position solve, chosen so that static equilibrium lands
    /// on the coordinates held by [`ModelBuilder::pin`](crate::ModelBuilder::pin) (a
    /// spring whose seat is set so the car stands at its design ride height and
    /// attitude). A model needs one `Installed` element per pinned coordinate and per
    /// [`ModelBuilder::tie`](crate::ModelBuilder::tie).
    Installed,
    /// From a given offset, [`ElementOptions::offset`]: hardware whose installed
    /// length is already known (a car's spring seats and bump-stop gaps fitted at its
    /// design position, then carrying a load case). Takes part in the static solve like
    /// a free element, so a load may settle the car onto a bump stop.
    Given,
}

/// Options of an element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementOptions {
    /// Origin of the extension.
    pub origin: Origin,
    /// Whether to report the total force as a `.load` channel beside the
    /// deviation from static (`.force`): a tire's normal load.
    pub load_channel: bool,
    /// How many identical elements in parallel this one stands for \[-\] (> 0; 1 by
    /// default): its force, tangents, stored energy and dissipated power are its law's
    /// times this. The bicycle lumps the two corners of an axle into one with 2 (fact 1
    /// of `reference-case.md`).
    pub scale: f64,
    /// The measure's value at which the law sees zero extension \[m\], for
    /// [`Origin::Given`] (finite; ignored by the other origins, which find it).
    pub offset: f64,
}

impl Default for ElementOptions {
    fn default() -> Self {
        ElementOptions { origin: Origin::Free, load_channel: false, scale: 1.0, offset: 0.0 }
    }
}
