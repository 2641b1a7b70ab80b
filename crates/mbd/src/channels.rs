//! Output channels: names, units and sign conventions, and the allocation-free
//! routine that fills one row of them.
//!
//! Order: `t`; per body and coordinate `<body>.<dof>`, `_dot`, `_ddot`
//! (deviation from static, velocity, acceleration); per contact
//! `road.<contact>.z`, `road.<contact>.z_dot`; per element
//! `<element>.deflection`, `.rate`, `.force` (deviations from static) and, where
//! asked for, `.load` (the total force, e.g. a tire's normal load); per command
//! `<element>.command` and `.actual` (held and actual value).

use crate::model::{Channel, Model, Quantity};
use crate::workspace::Workspace;

pub(crate) fn channel_list(model: &Model) -> Vec<Channel> {
    let mut ch = vec![Channel { name: "t".into(), unit: "s", description: "time".into(), quantity: Quantity::Time }];
    for (id, name, body) in model.bodies() {
        let o = model.body_offset(id);
        for (k, dof) in body.dof_names().iter().enumerate() {
            let unit = body.dof_unit(k);
            let sign = match *dof {
                "z" => "up positive, from static",
                "pitch" => "nose-up positive, from static",
                _ => "left side up positive, from static",
            };
            let units =
                [unit, if unit == "m" { "m/s" } else { "rad/s" }, if unit == "m" { "m/s^2" } else { "rad/s^2" }];
            for (order, suffix) in ["", "_dot", "_ddot"].iter().enumerate() {
                let what = ["", "rate of ", "acceleration of "][order];
                ch.push(Channel {
                    name: format!("{name}.{dof}{suffix}"),
                    unit: units[order],
                    description: format!("{what}{name} {dof} ({sign})"),
                    quantity: Quantity::Body { coord: o + k, order: order as u8 },
                });
            }
        }
    }
    for (i, c) in model.contacts.iter().enumerate() {
        for (order, (suffix, unit)) in [("z", "m"), ("z_dot", "m/s")].into_iter().enumerate() {
            ch.push(Channel {
                name: format!("road.{}.{suffix}", c.name),
                unit,
                description: format!(
                    "road {} under contact {} (up positive)",
                    ["height", "vertical velocity"][order],
                    c.name
                ),
                quantity: Quantity::Road { contact: i, order: order as u8 },
            });
        }
    }
    for (i, el) in model.elements.iter().enumerate() {
        let n = &el.name;
        ch.push(Channel {
            name: format!("{n}.deflection"),
            unit: "m",
            description: format!("{n} extension from static (positive: extended)"),
            quantity: Quantity::Deflection(i),
        });
        ch.push(Channel {
            name: format!("{n}.rate"),
            unit: "m/s",
            description: format!("{n} extension rate (positive: extending)"),
            quantity: Quantity::Rate(i),
        });
        ch.push(Channel {
            name: format!("{n}.force"),
            unit: "N",
            description: format!("{n} force change from static (positive: pushes its anchors apart)"),
            quantity: Quantity::Force(i),
        });
        if el.options.load_channel {
            ch.push(Channel {
                name: format!("{n}.load"),
                unit: "N",
                description: format!(
                    "{n} total force (positive: pushes its anchors apart; a tire's normal load, >= 0)"
                ),
                quantity: Quantity::Load(i),
            });
        }
    }
    for (k, c) in model.commands.iter().enumerate() {
        let n = &c.name;
        let unit = c.command.actuation.unit();
        let what = match c.command.actuation {
            crate::control::Actuation::Valve(_) => "damping coefficient",
            crate::control::Actuation::Force => "force (positive: pushes its anchors apart)",
        };
        ch.push(Channel {
            name: format!("{n}.command"),
            unit,
            description: format!("{n} commanded {what}, held since the last controller sample"),
            quantity: Quantity::Command(k),
        });
        ch.push(Channel {
            name: format!("{n}.actual"),
            unit,
            description: format!("{n} actual {what}, the command through its first-order lag"),
            quantity: Quantity::Actual(k),
        });
    }
    ch
}

/// Where an output row's accelerations are left in the workspace.
enum Accelerations {
    /// `out_dx[n..]`, by the compiled outputs.
    Compiled,
    /// `qdd`, by the evaluation.
    Evaluated,
}

impl Model {
    /// Fills `out` (length `channels().len()`) with the channels at `(t, x)`.
    /// Does not allocate. Runs compiled code where some is installed (as
    /// [`Model::rhs`]), the evaluation otherwise ([`Model::outputs_interpreted`]); the
    /// two agree bitwise.
    pub fn outputs(&self, ws: &mut Workspace, t: f64, x: &[f64], out: &mut [f64]) {
        assert_eq!(out.len(), self.channels.len(), "output row length");
        self.outputs_in(ws, t, x, self.channels.iter(), out);
    }

    /// [`Model::outputs`] of the channels `cols` only (indices into
    /// [`Model::channels`]), in their order: what a consumer that reads a few channels of
    /// every row (a study's metrics) asks for, bitwise those channels of the whole row.
    /// Does not allocate; panics if `out` is not one value per column or a column is
    /// not a channel (the caller's buffers, checked when they were made).
    pub fn outputs_of(&self, ws: &mut Workspace, t: f64, x: &[f64], cols: &[usize], out: &mut [f64]) {
        assert_eq!(out.len(), cols.len(), "output row length");
        self.outputs_in(ws, t, x, cols.iter().map(|&c| &self.channels[c]), out);
    }

    /// [`Model::outputs_of`], and the state's derivative at `(t, x)` into `dx` (length
    /// [`Model::nstates`]): the right-hand side an output row evaluates anyway, bitwise
    /// [`Model::rhs`] at the same point — what a fixed-step driver can start its next
    /// step from instead of evaluating it again.
    pub fn outputs_and_derivative(
        &self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        cols: &[usize],
        out: &mut [f64],
        dx: &mut [f64],
    ) {
        assert_eq!(out.len(), cols.len(), "output row length");
        assert_eq!(dx.len(), 2 * self.ndof, "derivative length");
        let n = self.ndof;
        let qdd = self.outputs_in(ws, t, x, cols.iter().map(|&c| &self.channels[c]), out);
        let (dq, dqd) = dx.split_at_mut(n);
        dq.copy_from_slice(&x[n..]);
        dqd.copy_from_slice(match qdd {
            Accelerations::Compiled => &ws.out_dx[n..],
            Accelerations::Evaluated => &ws.qdd,
        });
    }

    /// Writes `channels` at `(t, x)` into `out`; says where the accelerations it used
    /// are left in `ws`.
    fn outputs_in<'a>(
        &'a self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        channels: impl Iterator<Item = &'a Channel>,
        out: &mut [f64],
    ) -> Accelerations {
        match self.compiled.get() {
            // The compiled code reads the tracks; driven roads are the evaluation's.
            Some(code) if !ws.driven => {
                assert_eq!(ws.owner, self.id, "a workspace of another model");
                let tb = ws.branch_time(t);
                let Workspace { out_dx, out_fields, out_roads, gen_force, road_memo, held, actual, .. } = ws;
                code.outputs(self, t, tb, x, out_dx, gen_force, road_memo, out_fields, out_roads);
                let n = self.ndof;
                let (field, road) = (|i: usize| out_fields[i], |c: usize| out_roads[c]);
                self.write_outputs(t, x, &out_dx[n..], field, road, held, actual, channels, out);
                Accelerations::Compiled
            }
            _ => {
                self.interpreted_in(ws, t, x, channels, out);
                Accelerations::Evaluated
            }
        }
    }

    /// [`Model::outputs`] by the evaluation, whether or not compiled code is installed
    /// (what the compiled outputs are checked against).
    pub fn outputs_interpreted(&self, ws: &mut Workspace, t: f64, x: &[f64], out: &mut [f64]) {
        assert_eq!(out.len(), self.channels.len(), "output row length");
        self.interpreted_in(ws, t, x, self.channels.iter(), out);
    }

    fn interpreted_in<'a>(
        &'a self,
        ws: &mut Workspace,
        t: f64,
        x: &[f64],
        channels: impl Iterator<Item = &'a Channel>,
        out: &mut [f64],
    ) {
        self.evaluate(ws, t, x);
        let Workspace { records, anchors, qdd, held, actual, .. } = ws;
        let field = |i: usize| {
            let r = &records[i];
            [r.ext, r.rate, r.force]
        };
        let road = |c: usize| anchors[self.contacts[c].anchor];
        self.write_outputs(t, x, qdd, field, road, held, actual, channels, out);
    }

    /// `channels` from an evaluation's accelerations `qdd`, element `field`s
    /// (`[extension, rate, force]`) and contact `road`s (`[height, rate]`).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn write_outputs<'a>(
        &self,
        t: f64,
        x: &[f64],
        qdd: &[f64],
        field: impl Fn(usize) -> [f64; 3],
        road: impl Fn(usize) -> [f64; 2],
        held: &[[f64; 3]],
        actual: &[f64],
        channels: impl Iterator<Item = &'a Channel>,
        out: &mut [f64],
    ) {
        let n = self.ndof;
        for (o, c) in out.iter_mut().zip(channels) {
            *o = match c.quantity {
                Quantity::Time => t,
                Quantity::Body { coord, order: 0 } => x[coord] - self.q_static[coord],
                Quantity::Body { coord, order: 1 } => x[n + coord],
                Quantity::Body { coord, .. } => qdd[coord],
                Quantity::Road { contact, order } => road(contact)[order as usize],
                Quantity::Deflection(i) => field(i)[0] - self.e_static[i],
                Quantity::Rate(i) => field(i)[1],
                Quantity::Force(i) => field(i)[2] - self.f_static[i],
                Quantity::Load(i) => field(i)[2],
                Quantity::Command(k) => held[k][1],
                Quantity::Actual(k) => actual[k],
            };
        }
    }
}
