//! # jounce-jit — a model's right-hand side as machine code
//!
//! [`compile`] translates the flat lists of a [`Model`] (its anchors, points, roads,
//! groups, laws and scatter entries, `jounce_mbd::model`) into one straight-line
//! function with Cranelift and installs it in the model, whose
//! [`Model::rhs`](jounce_mbd::Model::rhs) then runs it. The core never depends on this
//! crate: it evaluates its lists itself (`Model::rhs_interpreted`), and that evaluation
//! is this code's oracle — compiled and evaluated right-hand sides agree bitwise on
//! every layout, kinematics, law and road (`tests/jit.rs`). This crate holds every
//! `unsafe` of jounce's libraries: calling generated code and the callbacks it makes.
//!
//! Where it pays: compiling costs about a millisecond and saves a few tens of
//! nanoseconds per evaluation, so it breaks even after some ten thousand evaluations
//! ([`COMPILE_BREAK_EVEN`], derived in docs/performance.md): the caller that knows a
//! run's length decides ([`compile_for`]; the CLI for fixed-step runs). Solvers know
//! nothing of it.
//!
//! The translation keeps the evaluation's floating-point operations and the order of
//! every chain of them (no fused multiply–adds, no reassociation). It departs from the
//! evaluation only where the result is bitwise the same:
//! - a multiply by ±1 is dropped or becomes a negation, `x + (−1)·y` becomes `x − y`,
//!   and a damper's `−c` is a negated constant: each such multiply would be a step of
//!   latency on the right-hand side's critical path;
//! - a sum's first term is stored, where the evaluation adds it to −0.0 (exactly it);
//! - the roads, which depend on the time only, come first;
//! - two choices are branch-free with `select`, which is the same value: the road's sine
//!   is evaluated before its start and then discarded, and `max(·, 0)` is a compare and
//!   select.
//!
//! It calls back into Rust only for `sin_cos` (the same libm call as the evaluation),
//! road profiles other than the sine, and laws it does not translate (tables) — none of
//! which panic. Laws of your own (`Law::Custom`) could panic, and a panic cannot unwind
//! through generated code, so a model with one is not compiled: the evaluation runs it.
//! So does a model with commanded elements (semi-active dampers, actuators), whose held
//! commands live in the workspace, and any model on a host Cranelift does not support.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{types, AbiParam, InstBuilder, MemFlagsData, Signature, Value};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, Linkage, Module};
use jounce_mbd::{Body, BumperSide, CompiledRhs, DamperShape, ForceLaw, Kinematics, Law, Model, Profile};

/// Right-hand side evaluations beyond which compiling a model pays for itself: about
/// a millisecond of compiling against 55–70 ns saved per evaluation of a bicycle or a
/// full car (docs/performance.md), so a 5-s RK4 run at 1 ms (20 000 evaluations)
/// compiles.
pub const COMPILE_BREAK_EVEN: u64 = 20_000;

/// Compiles `model`'s right-hand side to machine code and installs it (once; later
/// calls return at once); whether [`Model::rhs`](jounce_mbd::Model::rhs) now runs it.
/// Results are bitwise those of `Model::rhs_interpreted`. `false` (and the evaluation
/// runs) for a model with a law of your own or commanded elements, or on a host
/// Cranelift does not support.
pub fn compile(model: &Model) -> bool {
    if model.rhs_is_compiled() {
        return true;
    }
    if let Some(code) = Jit::compile(model) {
        // Another thread may have installed its copy first: either runs the same code.
        model.install_compiled(Box::new(code));
    }
    model.rhs_is_compiled()
}

/// Compiles ([`compile`]) if a run is expected to make at least
/// [`COMPILE_BREAK_EVEN`] evaluations, where compiling pays for itself; whether the
/// model runs compiled.
pub fn compile_for(model: &Model, evaluations: u64) -> bool {
    if evaluations >= COMPILE_BREAK_EVEN {
        compile(model)
    } else {
        model.rhs_is_compiled()
    }
}

/// `f(x, dx, gen, scratch, model, t, t_branch)`.
type RhsFn = unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *mut f64, *const Model, f64, f64);

/// Doubles of scratch the generated code needs (one `sin_cos` or road result).
const SCRATCH: usize = 2;

/// The compiled right-hand side of one model and the module that owns its code.
struct Jit {
    module: Option<JITModule>,
    func: RhsFn,
    /// [`Model::id`] of the model it was compiled from, and its coordinates.
    model: u64,
    ndof: usize,
}

// SAFETY: the generated code is immutable after `finalize_definitions` and is a pure
// function of its arguments; the module is only touched again to free it, in `drop`.
unsafe impl Send for Jit {}
unsafe impl Sync for Jit {}

impl std::fmt::Debug for Jit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Jit {{ model: {}, ndof: {} }}", self.model, self.ndof)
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

impl CompiledRhs for Jit {
    fn rhs(&self, model: &Model, t: f64, t_branch: f64, x: &[f64], dx: &mut [f64], gen: &mut [f64]) {
        let n = self.ndof;
        assert!(
            model.id() == self.model && x.len() == 2 * n && dx.len() == 2 * n && gen.len() == n,
            "compiled code: state, derivative or workspace of another model"
        );
        let mut scratch = [0.0f64; SCRATCH];
        // SAFETY: `model` is the model the code was compiled from (its id, just checked:
        // ids are unique per process), so every index and constant in the code is that
        // model's, and the buffers have the lengths it was compiled for.
        unsafe { (self.func)(x.as_ptr(), dx.as_mut_ptr(), gen.as_mut_ptr(), scratch.as_mut_ptr(), model, t, t_branch) }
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

extern "C" fn law_force(model: *const Model, i: usize, e: f64, v: f64) -> f64 {
    // SAFETY: `model` is the `&Model` the generated code was called with; `i` is one of
    // its elements (taken from it when the code was generated).
    unsafe { (&*model).law_of_member(i).eval(e, v).force }
}

extern "C" fn road(model: *const Model, track: usize, xs: f64, xb: f64, out: *mut f64) {
    // SAFETY: as above; `out` is the scratch, length ≥ 2.
    unsafe {
        let (z, slope) = (&*model).tracks()[track].eval(xs, xb);
        *out = z;
        *out.add(1) = slope;
    }
}

impl Jit {
    /// Compiles `model`; `None` where the evaluation must run instead (a law of your
    /// own, or a host or a failure of Cranelift).
    fn compile(model: &Model) -> Option<Jit> {
        if model.groups().iter().flat_map(|g| model.group_members(g)).any(|m| matches!(m.law, Law::Custom(_))) {
            return None;
        }
        // Commanded elements read their held commands from the workspace, which the
        // generated code does not see: the evaluation runs such a model.
        if !model.commands().is_empty() {
            return None;
        }
        // `sin_cos` returns its pair in two registers, as System V and AAPCS64 return a
        // struct of two doubles; Windows x64 returns it through memory, which the
        // generated call does not expect. The evaluation runs there (not tested on Windows).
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
        e.body(model, p[5], p[6]);
        e.b.finalize(frontend);
        let id = module.declare_function("jounce_rhs", Linkage::Local, &ctx.func.signature).ok()?;
        module.define_function(id, &mut ctx).ok()?;
        module.clear_context(&mut ctx);
        module.finalize_definitions().ok()?;
        let code = module.get_finalized_function(id);
        // SAFETY: `code` is the function just defined with exactly `RhsFn`'s signature.
        let func = unsafe { std::mem::transmute::<*const u8, RhsFn>(code) };
        Some(Jit { module: Some(module), func, model: model.id(), ndof: model.ndof() })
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
    /// `c₀·a + c₁·b` as the evaluation computes it, with a coefficient −1 turned into a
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

    /// The whole right-hand side, in the order of the evaluation (roads first).
    fn body(&mut self, model: &Model, t: Value, tb: Value) {
        let n = model.ndof();
        let (x, dx, gen_ptr) = (self.x, self.dx, self.gen);
        let mut anchors: Vec<Option<(Value, Value)>> = vec![None; model.n_anchors()];
        let (zero, one) = (self.c(0.0), self.c(1.0));
        // Roads first: they depend on the time only, so their sine calls can start while
        // the state (the previous stage's result) is still on its way.
        let speed = model.speed();
        for c in model.contacts() {
            let st = self.kmul(speed, t);
            let x0 = self.c(c.x0);
            let xs = self.add(x0, st);
            let sb = self.kmul(speed, tb);
            let xb = self.add(x0, sb);
            let track = &model.tracks()[c.track];
            let (z, slope) = match *track.profile() {
                Profile::Flat => (zero, zero),
                Profile::Sine { amplitude, start, .. } => {
                    let [k, ak] = track.sine_constants();
                    let st = self.c(start);
                    let d = self.sub(xs, st);
                    let arg = self.kmul(k, d);
                    let (s, co) = self.sin_cos(arg);
                    let z = self.kmul(amplitude, s);
                    let sl = self.kmul(ak, co);
                    let before = self.lt(xb, st);
                    (self.select(before, zero, z), self.select(before, zero, sl))
                }
                _ => {
                    let (ptr, model_ptr, scratch) = (self.ptr, self.model, self.scratch);
                    let tr = self.usize(c.track);
                    self.call(
                        road as *const () as usize,
                        &[ptr, ptr, types::F64, types::F64, ptr],
                        &[],
                        &[model_ptr, tr, xs, xb, scratch],
                    );
                    (self.load(scratch, 0), self.load(scratch, 1))
                }
            };
            // `slope * speed` in the evaluation: the product commutes exactly.
            let rate = self.kmul(speed, slope);
            anchors[c.anchor] = Some((z, rate));
        }
        // The angles' sines next, each loading only its own coordinate; the state is
        // loaded after the last call, so none of it is kept (spilled) across one: every
        // register holding a double is the callee's to clobber.
        let bodies = model.body_defs();
        let mut trig = vec![[zero, one, zero, one]; bodies.len()];
        for (i, b) in bodies.iter().enumerate() {
            let dof = b.offset + 1;
            match b.body {
                Body::Planar { kinematics: Kinematics::Exact, .. } => {
                    let pitch = self.load(x, dof);
                    let (s, c) = self.sin_cos(pitch);
                    trig[i] = [s, c, zero, one];
                }
                Body::Rigid { kinematics: Kinematics::Exact, .. } => {
                    let (pitch, roll) = (self.load(x, dof), self.load(x, dof + 1));
                    let (sa, ca) = self.sin_cos(pitch);
                    let (sp, cp) = self.sin_cos(roll);
                    trig[i] = [sa, ca, sp, cp];
                }
                _ => {}
            }
        }
        let q: Vec<Value> = (0..n).map(|i| self.load(x, i)).collect();
        let qd: Vec<Value> = (0..n).map(|i| self.load(x, n + i)).collect();
        for i in 0..n {
            anchors[i] = Some((q[i], qd[i]));
        }
        for (i, b) in bodies.iter().enumerate() {
            let dof = b.offset + 1;
            match b.body {
                Body::Planar { kinematics: Kinematics::SmallAngle, .. } => trig[i] = [q[dof], one, zero, one],
                Body::Rigid { kinematics: Kinematics::SmallAngle, .. } => trig[i] = [q[dof], one, q[dof + 1], one],
                _ => {}
            }
        }
        let mut jac: Vec<Option<Value>> = vec![None; model.n_jacobian_slots()];
        for (k, pd) in model.moving_points().iter().enumerate() {
            let (b, dof, x, y, anchor) = (pd.body, pd.offset, pd.x, pd.y, n + k);
            match pd.kind {
                Body::PointMass { .. } => unreachable!("a point mass has only its origin (checked when added)"),
                Body::Planar { .. } => {
                    let [sa, ca, _, _] = trig[b];
                    let j = self.kmul(x, ca);
                    let xs = self.kmul(x, sa);
                    let z = self.add(q[dof], xs);
                    let jw = self.mul(j, qd[dof + 1]);
                    let zd = self.add(qd[dof], jw);
                    anchors[anchor] = Some((z, zd));
                    jac[pd.slots[0]] = Some(j);
                }
                Body::Rigid { kinematics, .. } => {
                    let [sa, ca, sp, cp] = trig[b];
                    let xs = self.kmul(x, sa);
                    let z0 = self.add(q[dof], xs);
                    let (z, a, bb) = if kinematics == Kinematics::Exact {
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
                    jac[pd.slots[0]] = Some(a);
                    jac[pd.slots[1]] = Some(bb);
                }
            }
        }
        let anchor = |a: usize| anchors[a].expect("every anchor is set before the measures");
        let mut gen: Vec<Option<Value>> = vec![None; n];
        for g in model.groups() {
            let terms: Vec<(f64, (Value, Value))> =
                model.group_terms(g).iter().map(|t| (t.coeff, anchor(t.anchor))).collect();
            let (raw, v) = match terms[..] {
                [(c0, (z0, zd0)), (c1, (z1, zd1))] => (self.lin2([c0, c1], z0, z1), self.lin2([c0, c1], zd0, zd1)),
                _ => {
                    let (c0, (z0, zd0)) = terms[0];
                    let (mut raw, mut v) = (self.kmul(c0, z0), self.kmul(c0, zd0));
                    for &(c, (z, zd)) in &terms[1..] {
                        raw = self.add_term(raw, c, z);
                        v = self.add_term(v, c, zd);
                    }
                    (raw, v)
                }
            };
            let mut f_sum: Option<Value> = None;
            for (k, m) in model.group_members(g).iter().enumerate() {
                let er = self.c(m.e_ref);
                let e = self.sub(raw, er);
                let f = self.law(&m.law, g.members.0 + k, e, v);
                let f = self.kmul(m.scale, f);
                f_sum = Some(match f_sum {
                    Some(prev) => self.add(prev, f),
                    None => f,
                });
            }
            let f = f_sum.expect("a group has an element");
            for s in model.group_scatter(g) {
                // `(f·c)·1` is `f·c` exactly; with c = −1, `g + (−f)·j` is `g − f·j` exactly.
                let prev = gen[s.dof];
                let (c, subtract) = if s.coeff == -1.0 && prev.is_some() { (1.0, true) } else { (s.coeff, false) };
                let fc = self.kmul(c, f);
                let df = if s.slot == 0 { fc } else { self.mul(fc, jac[s.slot].expect("a Jacobian entry")) };
                gen[s.dof] = Some(match prev {
                    Some(prev) if subtract => self.sub(prev, df),
                    Some(prev) => self.add(prev, df),
                    None => df,
                });
            }
        }
        // A coordinate no element moves keeps the evaluation's starting −0.0.
        let neg_zero = self.c(-0.0);
        let gen: Vec<Value> = gen.into_iter().map(|g| g.unwrap_or(neg_zero)).collect();
        for (i, &g) in gen.iter().enumerate() {
            self.store(g, gen_ptr, i);
        }
        for (i, &v) in qd.iter().enumerate() {
            self.store(v, dx, i);
        }
        let gravity = self.c(model.gravity());
        for (bi, def) in bodies.iter().enumerate() {
            let o = def.offset;
            // `Body::accelerations_with`: `(f − h)/m`, `h = 0` (exactly `f/m`) but for the
            // exact rigid body's pitch and roll, then `− g` on the heave.
            let (mass, pitch, roll) = match def.body {
                Body::PointMass { mass } => (mass, None, None),
                Body::Planar { mass, i_yy, .. } => (mass, Some((self.c(i_yy), None)), None),
                Body::Rigid { mass, i_xx, i_yy, kinematics: Kinematics::SmallAngle, .. } => {
                    (mass, Some((self.c(i_yy), None)), Some((i_xx, None)))
                }
                Body::Rigid { mass, i_xx, i_yy, i_zz, kinematics: Kinematics::Exact } => {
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
                    (mass, Some((m1, Some(h1))), Some((i_xx, Some(h2))))
                }
            };
            let mv = self.c(mass);
            let a0 = self.b.ins().fdiv(gen[o], mv);
            let a0 = self.sub(a0, gravity);
            self.store(a0, dx, n + o);
            if let Some((m1, h1)) = pitch {
                let f1 = match h1 {
                    Some(h) => self.sub(gen[o + 1], h),
                    None => gen[o + 1],
                };
                let a1 = self.b.ins().fdiv(f1, m1);
                self.store(a1, dx, n + o + 1);
            }
            if let Some((ix, h2)) = roll {
                let f2 = match h2 {
                    Some(h) => self.sub(gen[o + 2], h),
                    None => gen[o + 2],
                };
                let ix = self.c(ix);
                let a2 = self.b.ins().fdiv(f2, ix);
                self.store(a2, dx, n + o + 2);
            }
        }
        self.b.ins().return_(&[]);
    }

    /// `acc + c·z` as the evaluation adds a term; `acc + (−1)·z` is `acc − z` exactly.
    fn add_term(&mut self, acc: Value, c: f64, z: Value) -> Value {
        if c == -1.0 {
            return self.sub(acc, z);
        }
        let cz = self.kmul(c, z);
        self.add(acc, cz)
    }

    /// Member `i`'s law at `(e, v)`, unscaled: the same operations as the law's own
    /// `eval`, or a call to it for the laws not translated here (tables).
    fn law(&mut self, law: &Law, i: usize, e: Value, v: Value) -> Value {
        let zero = self.c(0.0);
        match law {
            // `−k·e`.
            Law::Linear(l) => self.kmul(-l.stiffness, e),
            Law::Damper(d) => self.damper(v, d.compression, d.rebound, d.shape == DamperShape::Quadratic),
            // The law's `sign·k·p` with sign ±1: `(±1·k)·p` is `(±k)·p` exactly.
            Law::Bumper(b) if b.side == BumperSide::Jounce => {
                let ne = self.b.ins().fneg(e);
                let g = self.c(b.gap);
                let p = self.sub(ne, g);
                let p = self.max0(p);
                self.kmul(b.stiffness, p)
            }
            Law::Bumper(b) => {
                let g = self.c(b.gap);
                let p = self.sub(e, g);
                let p = self.max0(p);
                self.kmul(-b.stiffness, p)
            }
            Law::Tire(t) => {
                let ke = self.kmul(-t.stiffness, e);
                let cv = self.kmul(t.damping, v);
                let f = self.sub(ke, cv);
                let in_contact = self.lt(e, zero);
                let pushes = self.b.ins().fcmp(FloatCC::GreaterThan, f, zero);
                let both = self.b.ins().band(in_contact, pushes);
                self.select(both, f, zero)
            }
            _ => {
                let (ptr, model_ptr) = (self.ptr, self.model);
                let iv = self.usize(i);
                self.call(
                    law_force as *const () as usize,
                    &[ptr, ptr, types::F64, types::F64],
                    &[types::F64],
                    &[model_ptr, iv, e, v],
                )[0]
            }
        }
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
