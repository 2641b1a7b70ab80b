//! The tape compiled to machine code (Cranelift), on request (`Model::compile_rhs`).
//!
//! The interpreted tape still walks lists: per law it loads the law's constants and its
//! group's measure, dispatches on the kind, and stores the force; per scatter entry it
//! loads three indices. Those are the ~600 instructions per bicycle RHS the tape costs
//! above a hand-written one (1165 against 557, docs/performance.md). Here each tape
//! entry becomes the same arithmetic as straight-line code, with the model's constants
//! as immediates and every intermediate in a register: the tape is the intermediate
//! representation, and this module only translates it.
//!
//! The translation keeps the tape's floating-point operations and the order of every
//! chain of them (no fused multiply–adds, no reassociation), so `Model::rhs` through this
//! code equals the tape and the general evaluation bitwise (up to the sign of a zero;
//! `tests/tape.rs`). It departs from the tape only where the result is exactly the same:
//! - a multiply by ±1 is dropped or becomes a negation, `x + (−1)·y` becomes `x − y`,
//!   and a damper's `−c` is a negated constant; every such multiply was a step of
//!   latency on the right-hand side's critical path (−4 % of a bicycle RK4 run);
//! - the roads, which depend on the time only, come first;
//! - two choices are branch-free with `select`, which is the same value: the road's sine
//!   is evaluated before its start and then discarded, and `max(·, 0)` is a compare and
//!   select.
//!
//! It calls back into Rust only for `sin_cos` (the same libm call as the tape), road
//! profiles other than the sine, and table laws — none of which panic. Laws of your own
//! (`Kernel::Dyn`) could panic, and a panic cannot unwind through generated code, so a
//! model with one is not compiled: the interpreted tape runs it. So does any model on a
//! host Cranelift does not support.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{types, AbiParam, InstBuilder, MemFlagsData, Signature, Value};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, Linkage, Module};

use super::{Accel, Angles, Law, Point, Road, Tape, ONE};
use crate::body::{Body, Kinematics};
use crate::model::{Kernel, Model};

/// `f(x, dx, gen, scratch, model, t, t_branch)`.
type RhsFn = unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *mut f64, *const Model, f64, f64);

/// Doubles of scratch the generated code needs (one `sin_cos` or road result).
pub(crate) const SCRATCH: usize = 2;

/// The compiled right-hand side and the module that owns its code.
pub(crate) struct Jit {
    module: Option<JITModule>,
    func: RhsFn,
}

// SAFETY: the generated code is immutable after `finalize_definitions` and is a pure
// function of its arguments; the module is only touched again to free it, in `drop`.
unsafe impl Send for Jit {}
unsafe impl Sync for Jit {}

impl std::fmt::Debug for Jit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Jit")
    }
}

impl Drop for Jit {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: `func` is only reachable through `self`, which is being dropped.
            unsafe { m.free_memory() }
        }
    }
}

/// Two doubles returned in registers (`xmm0`, `xmm1` in System V, `d0`, `d1` in
/// AAPCS64, which is also how Cranelift returns two `f64`s; not on Windows, see
/// `Jit::compile`).
#[repr(C)]
struct Pair(f64, f64);

extern "C" fn sin_cos(x: f64) -> Pair {
    let (s, c) = x.sin_cos();
    Pair(s, c)
}

extern "C" fn element_force(model: *const Model, i: usize, e: f64, v: f64) -> f64 {
    // SAFETY: `model` is the `&Model` the generated code was called with; `i` was checked.
    unsafe { (&*model).elements[i].eval(e, v).force }
}

extern "C" fn road(model: *const Model, track: usize, xs: f64, xb: f64, out: *mut f64) {
    // SAFETY: as above; `out` is the scratch, length ≥ 2.
    unsafe {
        let (z, slope) = (&*model).tracks[track].eval(xs, xb);
        *out = z;
        *out.add(1) = slope;
    }
}

impl Jit {
    /// Compiles `tape` of `model`; `None` where the tape must run instead (a law of
    /// your own, or a host or a failure of Cranelift).
    pub(crate) fn compile(tape: &Tape, model: &Model) -> Option<Jit> {
        if model.elements.iter().any(|e| matches!(e.kernel, Kernel::Dyn)) {
            return None;
        }
        // `sin_cos` returns its pair in two registers, as System V and AAPCS64 return a
        // struct of two doubles; Windows x64 returns it through memory, which the
        // generated call does not expect. The tape runs there (not tested on Windows).
        if cfg!(windows) {
            return None;
        }
        let mut flags = settings::builder();
        flags.set("opt_level", "speed").ok()?;
        let isa = cranelift_native::builder().ok()?.finish(settings::Flags::new(flags)).ok()?;
        let mut module = JITModule::new(JITBuilder::with_isa(isa, default_libcall_names()));
        let ptr = module.target_config().pointer_type();
        let call_conv = module.isa().default_call_conv();
        let frontend = module.isa().frontend_config();
        let mut ctx = module.make_context();
        for _ in 0..5 {
            ctx.func.signature.params.push(AbiParam::new(ptr));
        }
        ctx.func.signature.params.push(AbiParam::new(types::F64));
        ctx.func.signature.params.push(AbiParam::new(types::F64));
        let mut fbc = FunctionBuilderContext::new();
        let mut b = FunctionBuilder::new(&mut ctx.func, &mut fbc);
        let block = b.create_block();
        b.append_block_params_for_function_params(block);
        b.switch_to_block(block);
        b.seal_block(block);
        let p: Vec<Value> = b.block_params(block).to_vec();
        let mut e = Emit { b, ptr, call_conv, x: p[0], dx: p[1], gen: p[2], scratch: p[3], model: p[4] };
        e.body(tape, model, p[5], p[6]);
        e.b.finalize(frontend);
        let id = module.declare_function("jounce_rhs", Linkage::Local, &ctx.func.signature).ok()?;
        module.define_function(id, &mut ctx).ok()?;
        module.clear_context(&mut ctx);
        module.finalize_definitions().ok()?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the function just defined with exactly `RhsFn`'s signature.
        let func = unsafe { std::mem::transmute::<*const u8, RhsFn>(code) };
        Some(Jit { module: Some(module), func })
    }

    /// Runs the compiled right-hand side, with `ws`'s generalized forces, scratch and
    /// solver interval.
    ///
    /// # Safety
    /// `x` and `dx` hold `2·ndof`, `ws.gen_force` `ndof` and `ws.tape.jit` [`SCRATCH`]
    /// doubles of the model this was compiled for, which `model` is.
    // Not inlined: inlined into some callers' loops (the criterion bench's among them)
    // the same code ran at 100–140 ns per bicycle RHS instead of 48 ns. The cause is
    // not pinned down (this VM has no hardware counters); a frame of its own avoids it.
    #[inline(never)]
    pub(crate) unsafe fn call(&self, model: &Model, ws: &mut crate::Workspace, t: f64, x: &[f64], dx: &mut [f64]) {
        let tb = ws.segment.map_or(t, |(a, b)| 0.5 * (a + b));
        let (gen, scratch) = (ws.gen_force.as_mut_ptr(), ws.tape.jit.as_mut_ptr());
        // SAFETY: forwarded to the caller; the code reads and writes only those ranges.
        unsafe { (self.func)(x.as_ptr(), dx.as_mut_ptr(), gen, scratch, model, t, tb) }
    }
}

struct Emit<'a> {
    b: FunctionBuilder<'a>,
    ptr: types::Type,
    call_conv: cranelift_codegen::isa::CallConv,
    x: Value,
    dx: Value,
    gen: Value,
    scratch: Value,
    model: Value,
}

impl Emit<'_> {
    fn c(&mut self, v: f64) -> Value {
        self.b.ins().f64const(v)
    }
    fn add(&mut self, a: Value, b: Value) -> Value {
        self.b.ins().fadd(a, b)
    }
    fn sub(&mut self, a: Value, b: Value) -> Value {
        self.b.ins().fsub(a, b)
    }
    fn mul(&mut self, a: Value, b: Value) -> Value {
        self.b.ins().fmul(a, b)
    }
    /// `k·a` for a constant `k`. By ±1 it is `a` or `−a` exactly, so no multiply is
    /// emitted: each would add its latency to the right-hand side's dependency chain.
    fn kmul(&mut self, k: f64, a: Value) -> Value {
        if k == 1.0 {
            return a;
        }
        if k == -1.0 {
            return self.b.ins().fneg(a);
        }
        let k = self.c(k);
        self.mul(k, a)
    }
    /// `c₀·a + c₁·b` as the tape computes it, with a coefficient −1 turned into a
    /// subtraction: `x + (−1)·y` is `x − y` exactly (and the sum commutes exactly).
    fn lin2(&mut self, c: [f64; 2], a: Value, b: Value) -> Value {
        if c[1] == -1.0 {
            let ta = self.kmul(c[0], a);
            self.sub(ta, b)
        } else if c[0] == -1.0 {
            let tb = self.kmul(c[1], b);
            self.sub(tb, a)
        } else {
            let (ta, tb) = (self.kmul(c[0], a), self.kmul(c[1], b));
            self.add(ta, tb)
        }
    }
    fn load(&mut self, base: Value, i: usize) -> Value {
        self.b.ins().load(types::F64, MemFlagsData::trusted(), base, (8 * i) as i32)
    }
    fn store(&mut self, v: Value, base: Value, i: usize) {
        self.b.ins().store(MemFlagsData::trusted(), v, base, (8 * i) as i32);
    }
    fn lt(&mut self, a: Value, b: Value) -> Value {
        self.b.ins().fcmp(FloatCC::LessThan, a, b)
    }
    fn select(&mut self, c: Value, a: Value, b: Value) -> Value {
        self.b.ins().select(c, a, b)
    }
    /// `a.max(0.0)`: `a` if `a > 0`, else 0 (also for NaN, as `f64::max`).
    fn max0(&mut self, a: Value) -> Value {
        let zero = self.c(0.0);
        let c = self.b.ins().fcmp(FloatCC::GreaterThan, a, zero);
        self.select(c, a, zero)
    }
    fn call(&mut self, f: usize, params: &[types::Type], rets: &[types::Type], args: &[Value]) -> Vec<Value> {
        let mut sig = Signature::new(self.call_conv);
        sig.params.extend(params.iter().map(|&t| AbiParam::new(t)));
        sig.returns.extend(rets.iter().map(|&t| AbiParam::new(t)));
        let sig = self.b.import_signature(sig);
        let callee = self.b.ins().iconst(self.ptr, f as i64);
        let inst = self.b.ins().call_indirect(sig, callee, args);
        self.b.inst_results(inst).to_vec()
    }
    fn sin_cos(&mut self, a: Value) -> (Value, Value) {
        let r = self.call(sin_cos as *const () as usize, &[types::F64], &[types::F64, types::F64], &[a]);
        (r[0], r[1])
    }
    fn usize(&mut self, i: usize) -> Value {
        self.b.ins().iconst(self.ptr, i as i64)
    }

    /// The whole right-hand side, in the order of `Tape::rhs`.
    fn body(&mut self, tape: &Tape, model: &Model, t: Value, tb: Value) {
        let n = model.ndof;
        let (x, dx, gen_ptr) = (self.x, self.dx, self.gen);
        let mut anchors: Vec<Option<(Value, Value)>> = vec![None; tape.n_anchors];
        let (zero, one) = (self.c(0.0), self.c(1.0));
        // Roads first: they depend on the time only, so their sine calls can start while
        // the state (the previous stage's result) is still on its way (−2 % of a bicycle
        // RK4 run against the tape's order, where they came after the points).
        let speed = model.speed;
        for c in &tape.contacts {
            let st = self.kmul(speed, t);
            let x0 = self.c(c.x0);
            let xs = self.add(x0, st);
            let sb = self.kmul(speed, tb);
            let xb = self.add(x0, sb);
            let (z, slope) = match c.road {
                Road::Flat => (zero, zero),
                Road::Sine { amplitude, k, ak, start } => {
                    let st = self.c(start);
                    let d = self.sub(xs, st);
                    let arg = self.kmul(k, d);
                    let (s, co) = self.sin_cos(arg);
                    let z = self.kmul(amplitude, s);
                    let sl = self.kmul(ak, co);
                    let before = self.lt(xb, st);
                    (self.select(before, zero, z), self.select(before, zero, sl))
                }
                Road::Other(track) => {
                    let (ptr, model_ptr, scratch) = (self.ptr, self.model, self.scratch);
                    let tr = self.usize(track);
                    self.call(
                        road as *const () as usize,
                        &[ptr, ptr, types::F64, types::F64, ptr],
                        &[],
                        &[model_ptr, tr, xs, xb, scratch],
                    );
                    (self.load(scratch, 0), self.load(scratch, 1))
                }
            };
            let rate = self.kmul(speed, slope);
            // `slope * speed` in the tape: the product commutes exactly.
            anchors[c.anchor] = Some((z, rate));
        }
        // The angles' sines next, each loading only its own coordinate; the state is
        // loaded after the last call, so none of it is kept (spilled) across one: every
        // register holding a double is the callee's to clobber.
        let mut trig = vec![[zero, one, zero, one]; model.bodies.len()];
        for a in &tape.angles {
            match *a {
                Angles::Pitch { body, dof } => {
                    let pitch = self.load(x, dof);
                    let (s, c) = self.sin_cos(pitch);
                    trig[body] = [s, c, zero, one];
                }
                Angles::PitchRoll { body, dof } => {
                    let (pitch, roll) = (self.load(x, dof), self.load(x, dof + 1));
                    let (sa, ca) = self.sin_cos(pitch);
                    let (sp, cp) = self.sin_cos(roll);
                    trig[body] = [sa, ca, sp, cp];
                }
                Angles::Small { .. } => {}
            }
        }
        let q: Vec<Value> = (0..n).map(|i| self.load(x, i)).collect();
        let qd: Vec<Value> = (0..n).map(|i| self.load(x, n + i)).collect();
        for i in 0..n {
            anchors[i] = Some((q[i], qd[i]));
        }
        for a in &tape.angles {
            if let Angles::Small { body, dof, ndof } = *a {
                let roll = if ndof == 2 { q[dof + 1] } else { zero };
                trig[body] = [q[dof], one, roll, one];
            }
        }
        let mut jac: Vec<Option<Value>> = vec![None; tape.n_jac.max(1)];
        for p in &tape.points {
            match *p {
                Point::Planar { anchor, body, dof, x, j1 } => {
                    let [sa, ca, _, _] = trig[body];
                    let j = self.kmul(x, ca);
                    let xs = self.kmul(x, sa);
                    let z = self.add(q[dof], xs);
                    let jw = self.mul(j, qd[dof + 1]);
                    let zd = self.add(qd[dof], jw);
                    anchors[anchor] = Some((z, zd));
                    jac[j1] = Some(j);
                }
                Point::Rigid { anchor, body, dof, x, y, exact, j1, j2 } => {
                    let [sa, ca, sp, cp] = trig[body];
                    let xs = self.kmul(x, sa);
                    let z0 = self.add(q[dof], xs);
                    let (z, a, bb) = if exact {
                        let yc = self.kmul(y, ca);
                        let ycs = self.mul(yc, sp);
                        let z = self.add(z0, ycs);
                        let xc = self.kmul(x, ca);
                        let ys = self.kmul(y, sa);
                        let yss = self.mul(ys, sp);
                        let a = self.sub(xc, yss);
                        let bb = self.mul(yc, cp);
                        (z, a, bb)
                    } else {
                        let ysp = self.kmul(y, sp);
                        let z = self.add(z0, ysp);
                        (z, self.c(x), self.c(y))
                    };
                    let w1 = self.mul(a, qd[dof + 1]);
                    let s1 = self.add(qd[dof], w1);
                    let w2 = self.mul(bb, qd[dof + 2]);
                    let zd = self.add(s1, w2);
                    anchors[anchor] = Some((z, zd));
                    jac[j1] = Some(a);
                    jac[j2] = Some(bb);
                }
            }
        }
        let anchor = |a: usize| anchors[a].expect("every anchor is set before the measures (Tape::check)");
        let mut measure: Vec<Option<(Value, Value)>> = vec![None; tape.n_groups];
        for m in &tape.measures2 {
            let ((z0, zd0), (z1, zd1)) = (anchor(m.a[0]), anchor(m.a[1]));
            let raw = self.lin2(m.c, z0, z1);
            let v = self.lin2(m.c, zd0, zd1);
            measure[m.group] = Some((raw, v));
        }
        for m in &tape.measures {
            let (mut raw, mut v) = (zero, zero);
            for &(a, c) in &tape.terms[m.terms.0..m.terms.1] {
                let (z, zd) = anchor(a);
                let cz = self.kmul(c, z);
                raw = self.add(raw, cz);
                let czd = self.kmul(c, zd);
                v = self.add(v, czd);
            }
            measure[m.group] = Some((raw, v));
        }
        let mut force: Vec<Option<Value>> = vec![None; tape.n_groups];
        for s in &tape.struts {
            let (raw, v) = measure[s.group].expect("measured");
            let [fs, k, es] = s.spring;
            let [fd, cc, cr] = s.damper;
            let [fj, gj, kj, ej] = s.jounce;
            let [fr, gr, kr, er] = s.rebound;
            let esv = self.c(es);
            let e = self.sub(raw, esv);
            let spring = self.kmul(-k, e);
            let spring = self.kmul(fs, spring);
            let damper = self.damper(v, cc, cr, s.quadratic);
            let damper = self.kmul(fd, damper);
            let ejv = self.c(ej);
            let e = self.sub(raw, ejv);
            let ne = self.b.ins().fneg(e);
            let gjv = self.c(gj);
            let pj = self.sub(ne, gjv);
            let pj = self.max0(pj);
            let jounce = self.kmul(kj, pj);
            let jounce = self.kmul(fj, jounce);
            let erv = self.c(er);
            let e = self.sub(raw, erv);
            let grv = self.c(gr);
            let pr = self.sub(e, grv);
            let pr = self.max0(pr);
            let rebound = self.kmul(-kr, pr);
            let rebound = self.kmul(fr, rebound);
            let f = self.add(spring, damper);
            let f = self.add(f, jounce);
            force[s.group] = Some(self.add(f, rebound));
        }
        for l in &tape.laws {
            let (raw, v) = measure[l.group].expect("measured");
            let er = self.c(l.e_ref);
            let e = self.sub(raw, er);
            let f = match l.law {
                Law::Linear { k } => self.kmul(-k, e),
                Law::DamperLinear { compression, rebound } => self.damper(v, compression, rebound, false),
                Law::DamperQuadratic { compression, rebound } => self.damper(v, compression, rebound, true),
                Law::BumperJounce { gap, k } => {
                    let ne = self.b.ins().fneg(e);
                    let g = self.c(gap);
                    let p = self.sub(ne, g);
                    let p = self.max0(p);
                    self.kmul(k, p)
                }
                Law::BumperRebound { gap, k } => {
                    let g = self.c(gap);
                    let p = self.sub(e, g);
                    let p = self.max0(p);
                    self.kmul(-k, p)
                }
                Law::Tire { k, c } => {
                    let ke = self.kmul(-k, e);
                    let cv = self.kmul(c, v);
                    let f = self.sub(ke, cv);
                    let in_contact = self.lt(e, zero);
                    let pushes = self.b.ins().fcmp(FloatCC::GreaterThan, f, zero);
                    let both = self.b.ins().band(in_contact, pushes);
                    self.select(both, f, zero)
                }
                Law::Element(i) => {
                    let (ptr, model_ptr) = (self.ptr, self.model);
                    let iv = self.usize(i);
                    self.call(
                        element_force as *const () as usize,
                        &[ptr, ptr, types::F64, types::F64],
                        &[types::F64],
                        &[model_ptr, iv, e, v],
                    )[0]
                }
            };
            let f = self.kmul(l.factor, f);
            force[l.group] = Some(match force[l.group] {
                Some(prev) if !l.first => self.add(prev, f),
                _ => f,
            });
        }
        let mut gen: Vec<Option<Value>> = vec![None; n];
        for &z in &tape.untouched {
            gen[z] = Some(zero);
        }
        for s in &tape.scatter {
            let f = force[s.group].expect("a force");
            // `(c·f)·1` is `c·f` exactly; with c = −1, `g + (−f)·j` is `g − f·j` exactly.
            let prev = gen[s.dof].filter(|_| !s.first);
            let (c, subtract) = if s.c == -1.0 && prev.is_some() { (1.0, true) } else { (s.c, false) };
            let fc = self.kmul(c, f);
            let df = if s.slot == ONE { fc } else { self.mul(fc, jac[s.slot].expect("a Jacobian entry")) };
            gen[s.dof] = Some(match prev {
                Some(prev) if subtract => self.sub(prev, df),
                Some(prev) => self.add(prev, df),
                None => df,
            });
        }
        let gen: Vec<Value> = gen.into_iter().map(|g| g.expect("every coordinate's force")).collect();
        for (i, &g) in gen.iter().enumerate() {
            self.store(g, gen_ptr, i);
        }
        for (i, &v) in qd.iter().enumerate() {
            self.store(v, dx, i);
        }
        let gravity = self.c(model.gravity);
        for a in &tape.accel {
            match *a {
                Accel::Point { dof, m } => {
                    let mv = self.c(m);
                    let a0 = self.b.ins().fdiv(gen[dof], mv);
                    let a0 = self.sub(a0, gravity);
                    self.store(a0, dx, n + dof);
                }
                Accel::Planar { dof, m, i } => {
                    let mv = self.c(m);
                    let a0 = self.b.ins().fdiv(gen[dof], mv);
                    let a0 = self.sub(a0, gravity);
                    self.store(a0, dx, n + dof);
                    let iv = self.c(i);
                    let a1 = self.b.ins().fdiv(gen[dof + 1], iv);
                    self.store(a1, dx, n + dof + 1);
                }
                Accel::Body(bi) => {
                    let def = &model.bodies[bi];
                    let o = def.offset;
                    let Body::Rigid { mass, i_xx, i_yy, i_zz, kinematics } = def.body else {
                        unreachable!("only rigid bodies go through Accel::Body")
                    };
                    let (m1, h1, h2) = if kinematics == Kinematics::Exact {
                        // `Body::mass_h`, operation for operation.
                        let [_, _, sp, cp] = trig[bi];
                        let dm = self.kmul((i_zz - i_yy) * 2.0, sp);
                        let dm = self.mul(dm, cp);
                        let a = self.kmul(i_yy, cp);
                        let a = self.mul(a, cp);
                        let bb = self.kmul(i_zz, sp);
                        let bb = self.mul(bb, sp);
                        let m1 = self.add(a, bb);
                        let h1 = self.mul(dm, qd[o + 2]);
                        let h1 = self.mul(h1, qd[o + 1]);
                        let h2 = self.kmul(-0.5, dm);
                        let h2 = self.mul(h2, qd[o + 1]);
                        let h2 = self.mul(h2, qd[o + 1]);
                        (m1, Some(h1), Some(h2))
                    } else {
                        (self.c(i_yy), None, None)
                    };
                    let mv = self.c(mass);
                    let a0 = self.b.ins().fdiv(gen[o], mv);
                    let a0 = self.sub(a0, gravity);
                    self.store(a0, dx, n + o);
                    let f1 = match h1 {
                        Some(h) => self.sub(gen[o + 1], h),
                        None => gen[o + 1],
                    };
                    let a1 = self.b.ins().fdiv(f1, m1);
                    self.store(a1, dx, n + o + 1);
                    let f2 = match h2 {
                        Some(h) => self.sub(gen[o + 2], h),
                        None => gen[o + 2],
                    };
                    let ix = self.c(i_xx);
                    let a2 = self.b.ins().fdiv(f2, ix);
                    self.store(a2, dx, n + o + 2);
                }
            }
        }
        self.b.ins().return_(&[]);
    }

    /// `−c·v` or `−c·v·|v|` with `c` by the sign of `v`, as `Law::force`.
    fn damper(&mut self, v: Value, compression: f64, rebound: f64, quadratic: bool) -> Value {
        let zero = self.c(0.0);
        let neg = self.lt(v, zero);
        // `−(c)` of the selected constant is the selected negated constant, exactly.
        let (cc, cr) = (self.c(-compression), self.c(-rebound));
        let nc = self.select(neg, cc, cr);
        let f = self.mul(nc, v);
        if quadratic {
            let av = self.b.ins().fabs(v);
            self.mul(f, av)
        } else {
            f
        }
    }
}
