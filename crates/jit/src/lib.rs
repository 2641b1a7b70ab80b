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
//! Beside it, a whole classical RK4 step as a function of its own
//! ([`CompiledRhs::rk4_step`], run by `Rk4Stepper` through `Model::rk4_step`): the four
//! right-hand sides — the right-hand side's body emitted in line four times, or, for a
//! run too short to pay for that compile ([`STEP_IN_LINE_BREAK_EVEN`]), four calls of it
//! — and the stage sums straight-line, the stepper's own operations in its order, so the
//! step is bitwise the stepper's four stages over the compiled right-hand side
//! (`tests/jit.rs`) in one call instead of four, without the stage loops.
//!
//! It calls back into Rust only for `sin_cos` beyond `jounce_mbd::trig::LIMIT` (where
//! the evaluation's is the C library's; below it the same operations are in line), road
//! profiles other than the sine, and laws it does not translate (tables) — none of
//! which panic. Laws of your own (`Law::Custom`) could panic, and a panic cannot unwind
//! through generated code, so a model with one is not compiled: the evaluation runs it.
//! So does a model with commanded elements (semi-active dampers, actuators), whose held
//! commands live in the workspace, and any model on a host Cranelift does not support.

use cranelift_codegen::ir::condcodes::{FloatCC, IntCC};
use std::sync::{Arc, Mutex, OnceLock};

use cranelift_codegen::ir::{
    types, AbiParam, BlockArg, Function, InstBuilder, MemFlagsData, Signature, UserFuncName, Value,
};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{default_libcall_names, Linkage, Module};
use jounce_mbd::{Body, BumperSide, CompiledRhs, DamperShape, ForceLaw, Kinematics, Law, Model, Profile};

/// Right-hand side evaluations beyond which compiling a model pays for itself: the
/// compile of the right-hand side, the outputs and the calling step (callgrind, the
/// bicycle: 24.1 M instructions with the sine and cosine in line) against ~4 500
/// instructions saved per RK4 step, four evaluations (6 484 evaluated, 1 961 compiled;
/// docs/performance.md), so ~21 000 evaluations: a 5-s RK4 run at 1 ms (20 000) is at
/// the break-even and compiles.
pub const COMPILE_BREAK_EVEN: u64 = 20_000;

/// Right-hand side evaluations beyond which an RK4 step with its four right-hand sides
/// in line pays for itself: its twelve in-line sines and cosines make the compile
/// 2.7 times the calling step's (callgrind, the bicycle, build included: 24.8 M → 64.7 M
/// instructions) and it saves about 34 instructions an evaluation (136 a step, 1 961 →
/// 1 825; the calls' arguments, saved registers and reloaded pointers), so about
/// 1.2 M evaluations, sixty 5-s runs at 1 ms. Below it, [`compile_for`] compiles a step
/// that calls the right-hand side.
pub const STEP_IN_LINE_BREAK_EVEN: u64 = 1_200_000;

/// Compiles `model`'s right-hand side to machine code of its own and installs it (once;
/// later calls return at once); whether [`Model::rhs`](jounce_mbd::Model::rhs) now runs
/// it. Results are bitwise those of `Model::rhs_interpreted`. `false` (and the
/// evaluation runs) for a model with a law of your own or commanded elements, or on a
/// host Cranelift does not support. The model's parameters are immediates in the code:
/// the fastest code for one long run (see [`compile_shared`] for many models), its RK4
/// step with the right-hand sides in line ([`STEP_IN_LINE_BREAK_EVEN`]).
pub fn compile(model: &Model) -> bool {
    install(model, false, true)
}

/// As [`compile`], but with the code of the model's *structure*: the function reads the
/// parameters (law coefficients, masses, inertias, points, preloads, the speed, the
/// road's constants) from an array of the model's, so that every model of the same
/// structure — a study's designs — runs one function compiled once per process
/// ([`CompiledRhs::code_id`] is the same). The first model of a structure costs a
/// compile as [`compile`] does; each later one the translation to IR and its comparison
/// (a tenth of the first's compile; callgrind, the bicycle), and each evaluation a few
/// per cent more than code of its own (its loads; docs/performance.md). Bitwise the evaluation's results, as
/// [`compile`]'s. Its RK4 step has the right-hand sides in line: the code serves every
/// design of the structure.
pub fn compile_shared(model: &Model) -> bool {
    install(model, true, true)
}

fn install(model: &Model, shared: bool, in_line: bool) -> bool {
    if model.rhs_is_compiled() {
        return true;
    }
    if let Some(code) = Jit::compile(model, shared, in_line) {
        // Another thread may have installed its copy first: either runs the same code.
        model.install_compiled(Box::new(code));
    }
    model.rhs_is_compiled()
}

/// Compiles ([`compile`]) if a run is expected to make at least
/// [`COMPILE_BREAK_EVEN`] evaluations, where compiling pays for itself, its RK4 step
/// with the right-hand sides in line from [`STEP_IN_LINE_BREAK_EVEN`] on; whether the
/// model runs compiled.
pub fn compile_for(model: &Model, evaluations: u64) -> bool {
    if evaluations >= COMPILE_BREAK_EVEN {
        install(model, false, evaluations >= STEP_IN_LINE_BREAK_EVEN)
    } else {
        model.rhs_is_compiled()
    }
}

/// The structure's code ([`compile_shared`]) for one of `designs` models of it (a
/// study's designs), if each run is expected to make at least [`COMPILE_BREAK_EVEN`]
/// evaluations (the break-even of the structure's first model; the later ones break
/// even sooner); whether the model runs compiled. Its RK4 step has the right-hand
/// sides in line where all the designs together make [`STEP_IN_LINE_BREAK_EVEN`]
/// evaluations: the designs share one compile, so it is their total that pays for the
/// in-line step's larger one, and below it (a study of fewer than about sixty 5-s
/// designs) the calling step's compile is the smaller serial part of the study (two
/// threads each compile the structure before their first design). Either step gives
/// the same bits; the two are kept apart, a structure's code of each kind compiled at
/// most once.
pub fn compile_shared_for(model: &Model, evaluations: u64, designs: u64) -> bool {
    if evaluations >= COMPILE_BREAK_EVEN {
        install(model, true, evaluations.saturating_mul(designs) >= STEP_IN_LINE_BREAK_EVEN)
    } else {
        model.rhs_is_compiled()
    }
}

/// `f(x, dx, gen, scratch, model, params, memo, t, t_branch)`.
type RhsFn =
    unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *mut f64, *const Model, *const f64, *mut f64, f64, f64);

/// `f(x, dx, gen, scratch, model, params, memo, t, t_branch, fields, roads)`: the right-hand
/// side, storing each element's `[extension, rate, force]` and each contact's `[height,
/// rate]` as it goes.
type OutputsFn = unsafe extern "C" fn(
    *const f64,
    *mut f64,
    *mut f64,
    *mut f64,
    *const Model,
    *const f64,
    *mut f64,
    f64,
    f64,
    *mut f64,
    *mut f64,
);

/// `f(x, k, gen, scratch, model, params, memo, times, rhs, k1_given)`: one RK4 step in
/// place, its stages calls of `rhs` (the structure's [`RhsFn`]) or that function's body
/// in line (see [`CompiledRhs::rk4_step`] for `k` and `times`).
type StepFn = unsafe extern "C" fn(
    *mut f64,
    *mut f64,
    *mut f64,
    *mut f64,
    *const Model,
    *const f64,
    *mut f64,
    *const f64,
    RhsFn,
    usize,
);

/// Doubles of scratch the generated code needs (one `sin_cos` or road result).
const SCRATCH: usize = 2;

/// Compiled functions kept for reuse, at most (the oldest is dropped first; models
/// holding it keep it alive).
const CACHE: usize = 64;

/// The compiled functions of one structure and the module that owns their code, shared
/// by every model of that structure: the code reads each model's parameters from that
/// model's array, so models that differ only in parameter values (a study's designs)
/// run the same code.
/// Two models share it when their right-hand sides' IR is the same ([`Key`]): the IR has
/// every instruction, constant and parameter slot, and no parameter value, so equal IR is
/// equal code for both.
struct Code {
    module: Option<JITModule>,
    func: RhsFn,
    outputs: OutputsFn,
    /// A whole RK4 step, its stages calls of `func` or its body in line.
    step: StepFn,
    /// What another model's must equal to share it (`None` for code of a model's own).
    key: Option<Key>,
}

/// The key of a structure's code: the right-hand side's IR, compared as Cranelift's
/// data (`Function`'s equality: every instruction, operand, immediate and block, which
/// is all that its printed text shows, so equal IR prints equal), and the elements and
/// contacts the outputs' function stores records at. Printing the IR to compare it was
/// three quarters of a later design's compile.
#[derive(PartialEq)]
struct Key {
    rhs: Function,
    /// Whether the RK4 step has the right-hand sides in line (else it calls them).
    in_line: bool,
    /// The members' elements in member order, and the number of contacts.
    records: (Vec<usize>, usize),
}

// SAFETY: the generated code is immutable after `finalize_definitions` and is a pure
// function of its arguments; the module is only touched again to free it, in `drop`.
unsafe impl Send for Code {}
unsafe impl Sync for Code {}

impl Drop for Code {
    fn drop(&mut self) {
        if let Some(m) = self.module.take() {
            // SAFETY: `func` is only reachable through `self`, which is being dropped
            // (every model holding it has let go of its `Arc`).
            unsafe { m.free_memory() }
        }
    }
}

/// The compiled right-hand side installed in one model: the shared code, and this
/// model's values of its parameters.
struct Jit {
    code: Arc<Code>,
    params: Box<[f64]>,
    /// [`Model::id`] of the model it was made for, and its coordinates.
    model: u64,
    ndof: usize,
}

impl std::fmt::Debug for Jit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Jit {{ model: {}, ndof: {}, parameters: {} }}", self.model, self.ndof, self.params.len())
    }
}

/// The raw arguments of a compiled function: `x, dx, gen, scratch, params, memo`.
type Args = (*const f64, *mut f64, *mut f64, *mut f64, *const f64, *mut f64);

impl Jit {
    /// The arguments the code takes, once it is checked that `model` is the one this
    /// was made for and the buffers have the lengths the code reads and writes (a panic
    /// otherwise).
    fn args(
        &self,
        model: &Model,
        x: &[f64],
        dx: &mut [f64],
        gen: &mut [f64],
        scratch: &mut [f64; SCRATCH],
        memo: &mut [f64],
    ) -> Args {
        let n = self.ndof;
        assert!(
            model.id() == self.model
                && x.len() == 2 * n
                && dx.len() == 2 * n
                && gen.len() == n
                && memo.len() == jounce_mbd::road_memo_len(model),
            "compiled code: state, derivative or workspace of another model"
        );
        (x.as_ptr(), dx.as_mut_ptr(), gen.as_mut_ptr(), scratch.as_mut_ptr(), self.params.as_ptr(), memo.as_mut_ptr())
    }
}

impl CompiledRhs for Jit {
    fn code_id(&self) -> usize {
        Arc::as_ptr(&self.code) as usize
    }

    fn rk4_step(
        &self,
        model: &Model,
        times: &[f64; jounce_mbd::RK4_TIMES],
        k1_given: bool,
        x: &mut [f64],
        k: &mut [f64],
        gen: &mut [f64],
        memo: &mut [f64],
    ) -> bool {
        let mut scratch = [0.0f64; SCRATCH];
        let n = 2 * self.ndof;
        assert!(k.len() == 5 * n, "compiled code: RK4 buffers of another model");
        // The checks `rhs` makes, on the state and on `k1` (each stage's derivative has
        // its length, and the stage state too).
        let (_, _, gen, scr, params, memo) = self.args(model, x, &mut k[..n], gen, &mut scratch, memo);
        let (x, k) = (x.as_mut_ptr(), k.as_mut_ptr());
        // SAFETY: as `rhs`, for each of the four stages the step makes: `x` and the five
        // buffers of `k` have the model's `n` states each (checked above and by `args`),
        // `times` holds the nine values the code loads, and `func` is this code's own
        // right-hand side, whose signature the step was generated with.
        unsafe {
            (self.code.step)(x, k, gen, scr, model, params, memo, times.as_ptr(), self.code.func, usize::from(k1_given))
        };
        true
    }

    fn outputs(
        &self,
        model: &Model,
        t: f64,
        t_branch: f64,
        x: &[f64],
        dx: &mut [f64],
        gen: &mut [f64],
        memo: &mut [f64],
        fields: &mut [[f64; 3]],
        roads: &mut [[f64; 2]],
    ) {
        let mut scratch = [0.0f64; SCRATCH];
        let (x, dx, gen, scr, params, memo) = self.args(model, x, dx, gen, &mut scratch, memo);
        assert!(
            fields.len() == model.elements().len() && roads.len() == model.contacts().len(),
            "compiled code: outputs of another model"
        );
        let (fields, roads) = (fields.as_mut_ptr().cast::<f64>(), roads.as_mut_ptr().cast::<f64>());
        // SAFETY: as `rhs`; `fields` holds 3 doubles an element and `roads` 2 a contact
        // (checked above), contiguous, which is where the code stores them.
        unsafe { (self.code.outputs)(x, dx, gen, scr, model, params, memo, t, t_branch, fields, roads) }
    }

    fn rhs(&self, model: &Model, t: f64, t_branch: f64, x: &[f64], dx: &mut [f64], gen: &mut [f64], memo: &mut [f64]) {
        let mut scratch = [0.0f64; SCRATCH];
        let (x, dx, gen, scr, params, memo) = self.args(model, x, dx, gen, &mut scratch, memo);
        // SAFETY: `model` is the model this was made for (its id, just checked: ids are
        // unique per process), whose IR is the code's (compared when it was
        // made), so every index in the code is that model's and `params` holds every
        // slot the code loads; the buffers have the lengths it was compiled for.
        unsafe { (self.code.func)(x, dx, gen, scr, model, params, memo, t, t_branch) }
    }
}

/// Two doubles returned in registers (`xmm0`, `xmm1` in System V, `d0`, `d1` in
/// AAPCS64, which is also how Cranelift returns two `f64`s; not on Windows, see
/// `Jit::compile`).
#[repr(C)]
struct Pair(f64, f64);

extern "C" fn sin_cos(x: f64) -> Pair {
    let (s, c) = jounce_mbd::trig::sin_cos(x);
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

/// The host's instruction set, set up once (probing the CPU is not free).
fn isa() -> Option<&'static cranelift_codegen::isa::OwnedTargetIsa> {
    static ISA: OnceLock<Option<cranelift_codegen::isa::OwnedTargetIsa>> = OnceLock::new();
    ISA.get_or_init(|| {
        let mut flags = settings::builder();
        flags.set("opt_level", "speed").ok()?;
        // Cranelift's IR verifier was a third of a compile (callgrind: 4.4 of 12.5 M
        // instructions for the bicycle's two functions). The IR is a function of the
        // model's lists alone and is verified in every build with debug assertions — the
        // tests', over every model they compile — so an optimised build skips it.
        flags.set("enable_verifier", if cfg!(debug_assertions) { "true" } else { "false" }).ok()?;
        cranelift_native::builder().ok()?.finish(settings::Flags::new(flags)).ok()
    })
    .as_ref()
}

/// The compiled functions kept for reuse, newest last.
fn cache() -> &'static Mutex<Vec<Arc<Code>>> {
    static CODES: Mutex<Vec<Arc<Code>>> = Mutex::new(Vec::new());
    &CODES
}

impl Jit {
    /// Compiles `model`, or reuses the code of a model of the same structure; `None`
    /// where the evaluation must run instead (a law of your own, or a host or a failure
    /// of Cranelift).
    fn compile(model: &Model, shared: bool, in_line: bool) -> Option<Jit> {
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
        let isa = isa()?;
        let (rhs, params) = Self::function(isa, model, shared, false);
        let records = || Self::function(isa, model, shared, true).0;
        let step = |rhs: &Function| {
            Self::step_function(isa, model, rhs.signature.clone(), in_line.then_some((shared, &params[..])))
        };
        if !shared {
            let code = Arc::new(Self::machine_code(isa, step(&rhs), rhs, records(), None)?);
            return Some(Jit { code, params, model: model.id(), ndof: model.ndof() });
        }
        // The outputs' function is the right-hand side's with the records stored: at
        // each member's element, in member order, and at each contact. Its key is the
        // right-hand side's IR and those elements.
        let elements: Vec<usize> =
            model.groups().iter().flat_map(|g| model.group_members(g)).map(|m| m.element).collect();
        let key = Key { rhs, in_line, records: (elements, model.contacts().len()) };
        let cached = cache().lock().ok().and_then(|c| c.iter().find(|k| k.key.as_ref() == Some(&key)).cloned());
        let code = match cached {
            Some(code) => code,
            None => {
                let rhs = key.rhs.clone();
                let code = Arc::new(Self::machine_code(isa, step(&rhs), rhs, records(), Some(key))?);
                match cache().lock() {
                    // Another thread may have compiled the same structure meanwhile: its
                    // code is kept once, and this model shares it.
                    Ok(mut c) => match c.iter().find(|k| k.key == code.key) {
                        Some(first) => first.clone(),
                        None => {
                            if c.len() == CACHE {
                                c.remove(0);
                            }
                            c.push(code.clone());
                            code
                        }
                    },
                    Err(_) => code,
                }
            }
        };
        Some(Jit { code, params, model: model.id(), ndof: model.ndof() })
    }

    /// The IR of `model`'s right-hand side (or with `records`, of its outputs), and the
    /// values of the parameters it loads (none unless `shared`).
    fn function(
        isa: &cranelift_codegen::isa::OwnedTargetIsa,
        model: &Model,
        shared: bool,
        records: bool,
    ) -> (Function, Box<[f64]>) {
        let ptr = isa.pointer_type();
        let call_conv = isa.default_call_conv();
        let mut sig = Signature::new(call_conv);
        for _ in 0..7 {
            sig.params.push(AbiParam::new(ptr));
        }
        sig.params.push(AbiParam::new(types::F64));
        sig.params.push(AbiParam::new(types::F64));
        if records {
            sig.params.push(AbiParam::new(ptr));
            sig.params.push(AbiParam::new(ptr));
        }
        let mut func = Function::with_name_signature(UserFuncName::user(0, u32::from(records)), sig);
        let mut fbc = FunctionBuilderContext::new();
        let mut b = FunctionBuilder::new(&mut func, &mut fbc);
        let block = b.create_block();
        b.append_block_params_for_function_params(block);
        b.switch_to_block(block);
        b.seal_block(block);
        let p: Vec<Value> = b.block_params(block).to_vec();
        let args = [p[0], p[1], p[2], p[3], p[4], p[5], p[6]];
        let mut e = Emit::new(b, isa, args, shared, records.then(|| (p[9], p[10])));
        e.body(model, p[7], p[8]);
        e.b.ins().return_(&[]);
        e.b.finalize(isa.frontend_config());
        let values = e.values.into_boxed_slice();
        (func, values)
    }

    /// One classical RK4 step of `model`'s states as IR: the four right-hand sides, the
    /// stage states and the update as straight-line sums — each the very operation
    /// `jounce_solvers::Rk4Stepper` makes (`x + a·k`; `x + w·((k1 + 2·(k2 + k3)) + k4)`),
    /// in its order, none fused, so the step is bitwise the stepper's over
    /// [`CompiledRhs::rhs`]. What it saves is the stepper's per-stage work: three calls
    /// through the model, their checks, and the stage loops.
    ///
    /// The right-hand sides are calls of the structure's function (`rhs_sig`, passed in
    /// at run time), or with `in_line` that function's body emitted in the step four
    /// times ([`Emit::body`] over the stage state and into its buffer; `values` are the
    /// parameters it loads, the same slots each time), which saves each call's arguments,
    /// the saving and restoring of registers and the reloading of the pointers, at about
    /// twice the compile (docs/performance.md).
    fn step_function(
        isa: &cranelift_codegen::isa::OwnedTargetIsa,
        model: &Model,
        rhs_sig: Signature,
        in_line: Option<(bool, &[f64])>,
    ) -> Function {
        let n = model.nstates();
        let ptr = isa.pointer_type();
        let call_conv = isa.default_call_conv();
        let mut sig = Signature::new(call_conv);
        sig.params.extend(std::iter::repeat_n(AbiParam::new(ptr), 10));
        let mut func = Function::with_name_signature(UserFuncName::user(0, 2), sig);
        let mut fbc = FunctionBuilderContext::new();
        let mut b = FunctionBuilder::new(&mut func, &mut fbc);
        let (entry, first, stages) = (b.create_block(), b.create_block(), b.create_block());
        b.append_block_params_for_function_params(entry);
        b.switch_to_block(entry);
        let p: Vec<Value> = b.block_params(entry).to_vec();
        let [x, k, gen, scratch, model_ptr, params, memo, times, rhs_fn, k1_given] = p[..] else {
            unreachable!("ten parameters")
        };
        let sig_ref = b.import_signature(rhs_sig);
        let flags = MemFlagsData::trusted();
        let time = |b: &mut FunctionBuilder, i: usize| b.ins().load(types::F64, flags, times, (8 * i) as i32);
        // The j-th of the buffers in `k` (k1, k2, k3, k4, the stage state).
        let buf = |b: &mut FunctionBuilder, j: usize| b.ins().iadd_imm_s(k, (8 * n * j) as i64);
        // The right-hand side at `(t, tb, state)` into `out`.
        let rhs = builder_through(|mut b, state, out, t, tb| {
            let args = [state, out, gen, scratch, model_ptr, params, memo];
            let Some((shared, values)) = in_line else {
                b.ins().call_indirect(sig_ref, rhs_fn, &[&args[..], &[t, tb]].concat());
                return b;
            };
            let mut e = Emit::new(b, isa, args, shared, None);
            e.body(model, t, tb);
            debug_assert_eq!(e.values, values, "each stage loads the right-hand side's parameters");
            e.b
        });
        // Every buffer address in the entry block, which dominates both paths.
        let [k1, k2, k3, k4, tmp] = [0, 1, 2, 3, 4].map(|j| buf(&mut b, j));
        b.ins().brif(k1_given, stages, &[], first, &[]);
        b.seal_block(first);
        b.switch_to_block(first);
        let (t, tb) = (time(&mut b, 3), time(&mut b, 6));
        let mut b = rhs(b, x, k1, t, tb);
        b.ins().jump(stages, &[]);
        b.seal_block(stages);
        b.switch_to_block(stages);
        let (half, h, w) = (time(&mut b, 0), time(&mut b, 1), time(&mut b, 2));
        let (t2, t4, tb2, tb4) = (time(&mut b, 4), time(&mut b, 5), time(&mut b, 7), time(&mut b, 8));
        let load =
            |b: &mut FunctionBuilder, base: Value, i: usize| b.ins().load(types::F64, flags, base, (8 * i) as i32);
        // tmp = x + a·kj
        let stage = |b: &mut FunctionBuilder, a: Value, kj: Value| {
            for i in 0..n {
                let (xi, ki) = (load(b, x, i), load(b, kj, i));
                let ak = b.ins().fmul(a, ki);
                let v = b.ins().fadd(xi, ak);
                b.ins().store(flags, v, tmp, (8 * i) as i32);
            }
        };
        stage(&mut b, half, k1);
        let mut b = rhs(b, tmp, k2, t2, tb2);
        stage(&mut b, half, k2);
        let mut b = rhs(b, tmp, k3, t2, tb2);
        stage(&mut b, h, k3);
        let mut b = rhs(b, tmp, k4, t4, tb4);
        let two = b.ins().f64const(2.0);
        for i in 0..n {
            let (a1, a2, a3, a4) = (load(&mut b, k1, i), load(&mut b, k2, i), load(&mut b, k3, i), load(&mut b, k4, i));
            let s23 = b.ins().fadd(a2, a3);
            let d23 = b.ins().fmul(two, s23);
            let s = b.ins().fadd(a1, d23);
            let s = b.ins().fadd(s, a4);
            let ws = b.ins().fmul(w, s);
            let xi = load(&mut b, x, i);
            let v = b.ins().fadd(xi, ws);
            b.ins().store(flags, v, x, (8 * i) as i32);
        }
        b.ins().return_(&[]);
        b.seal_block(entry);
        b.finalize(isa.frontend_config());
        func
    }

    /// The RK4 step, the right-hand side and the outputs as machine code in a module of
    /// their own, kept under `key` (`None`: code of a model's own, never shared).
    fn machine_code(
        isa: &cranelift_codegen::isa::OwnedTargetIsa,
        step: Function,
        rhs: Function,
        outputs: Function,
        key: Option<Key>,
    ) -> Option<Code> {
        let mut module = JITModule::new(JITBuilder::with_isa(isa.clone(), default_libcall_names()));
        let mut ids = vec![];
        for (name, func) in [("jounce_rhs", rhs), ("jounce_outputs", outputs), ("jounce_step", step)] {
            let mut ctx = cranelift_codegen::Context::for_function(func);
            let id = module.declare_function(name, Linkage::Local, &ctx.func.signature).ok()?;
            module.define_function(id, &mut ctx).ok()?;
            module.clear_context(&mut ctx);
            ids.push(id);
        }
        module.finalize_definitions().ok()?;
        let [rhs, outputs, step] = [0, 1, 2].map(|i| module.get_finalized_function(ids[i]));
        // SAFETY: each is the function just defined with exactly that signature.
        let (func, outputs, step) = unsafe {
            (
                std::mem::transmute::<*const u8, RhsFn>(rhs),
                std::mem::transmute::<*const u8, OutputsFn>(outputs),
                std::mem::transmute::<*const u8, StepFn>(step),
            )
        };
        Some(Code { module: Some(module), func, outputs, step, key })
    }
}

/// `f` as a closure that hands back the builder it is given, whatever its lifetime
/// (which a closure's own signature cannot say).
fn builder_through<F>(f: F) -> F
where
    F: for<'a> Fn(FunctionBuilder<'a>, Value, Value, Value, Value) -> FunctionBuilder<'a>,
{
    f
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
    /// The workspace's road memo (see [`Emit::memoized_roads`]).
    memo: Value,
    /// Code shared by the models of one structure (parameters loaded from the array)
    /// or of its own (parameters as immediates).
    shared: bool,
    /// The parameter array's address, and the values its slots take for this model,
    /// in the order the code loads them.
    params: Value,
    values: Vec<f64>,
    /// For the outputs: where each element's `[extension, rate, force]` and each
    /// contact's `[height, rate]` go.
    records: Option<(Value, Value)>,
}

impl<'a> Emit<'a> {
    /// An emitter into `b` of the right-hand side over `args`, the right-hand side's
    /// pointer arguments in [`RhsFn`]'s order (`x, dx, gen, scratch, model, params,
    /// memo`), with the outputs' record pointers where it emits the outputs.
    fn new(
        b: FunctionBuilder<'a>,
        isa: &cranelift_codegen::isa::OwnedTargetIsa,
        args: [Value; 7],
        shared: bool,
        records: Option<(Value, Value)>,
    ) -> Self {
        let [x, dx, gen, scratch, model, params, memo] = args;
        let (ptr, call_conv) = (isa.pointer_type(), isa.default_call_conv());
        Emit { b, ptr, call_conv, x, dx, gen, scratch, model, memo, shared, params, values: vec![], records }
    }

    /// A constant of the code's structure (0, 1, −0, −½: what any model of this
    /// structure has), as an immediate.
    fn c(&mut self, v: f64) -> Value {
        self.b.ins().f64const(v)
    }
    /// A parameter of the model (a law's coefficient, a mass, a point's coordinate, a
    /// preload, the speed): loaded from the parameter array at run time, so that models
    /// which differ only in such values share one compiled function (see [`Code`]).
    fn p(&mut self, v: f64) -> Value {
        if !self.shared {
            return self.c(v);
        }
        let i = self.values.len();
        self.values.push(v);
        self.b.ins().load(
            types::F64,
            MemFlagsData::trusted().with_readonly().with_can_move(),
            self.params,
            (8 * i) as i32,
        )
    }
    /// `k·a` for a parameter `k` (folded as [`Emit::kmul`] folds it in code of its own).
    fn pmul(&mut self, k: f64, a: Value) -> Value {
        if !self.shared {
            return self.kmul(k, a);
        }
        let k = self.p(k);
        self.mul(a, k)
    }
    /// `k·a` for a coefficient of the model's kinematics (a measure's term, a scatter
    /// entry, a member's scale): ±1 — what joints and struts have — is structure, folded
    /// as [`Emit::kmul`] folds it; any other value is a parameter.
    fn cmul(&mut self, k: f64, a: Value) -> Value {
        if k == 1.0 || k == -1.0 {
            self.kmul(k, a)
        } else {
            self.pmul(k, a)
        }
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
    ///
    /// It is emitted as `a·k` (so is [`Emit::pmul`]'s): the product commutes exactly (a
    /// NaN `a` gives the result its payload in either order, `k` is never NaN), and x86
    /// takes a memory operand only as the second factor, so a constant or a parameter
    /// used once goes into the multiply itself instead of through a register first (an
    /// immediate took two instructions: `movabs` to an integer register, then `vmovq`).
    fn kmul(&mut self, k: f64, a: Value) -> Value {
        if k == 1.0 {
            return a;
        }
        if k == -1.0 {
            return self.b.ins().fneg(a);
        }
        let k = self.c(k);
        self.mul(a, k)
    }
    /// `c₀·a + c₁·b` as the evaluation computes it, with a coefficient −1 turned into a
    /// subtraction: `x + (−1)·y` is `x − y` exactly (and the sum commutes exactly).
    fn lin2(&mut self, c: [f64; 2], a: Value, b: Value) -> Value {
        if c[1] == -1.0 {
            let ta = self.cmul(c[0], a);
            self.sub(ta, b)
        } else if c[0] == -1.0 {
            let tb = self.cmul(c[1], b);
            self.sub(tb, a)
        } else {
            let (ta, tb) = (self.cmul(c[0], a), self.cmul(c[1], b));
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
    /// [`jounce_mbd::trig::sin_cos`] in line: the same operations in the same order (below
    /// `trig::SMALL` the kernels alone; else the reduction, the kernels and the quadrant;
    /// the quadrant's swaps and the signs as bit operations, which are exact), so the same
    /// bits, with no call and nothing spilled across one. Beyond
    /// [`trig::LIMIT`](jounce_mbd::trig::LIMIT), and for NaN, the helper, which takes the
    /// C library's values there as the evaluation does.
    fn sin_cos(&mut self, x: Value) -> (Value, Value) {
        use jounce_mbd::trig::{LIMIT, P1, P2, P3, ROUND, SMALL, TWO_OVER_PI};
        let [small, large, fast, slow, merge] = [(); 5].map(|_| self.b.create_block());
        self.b.append_block_param(merge, types::F64);
        self.b.append_block_param(merge, types::F64);
        let a = self.b.ins().fabs(x);
        let flags = MemFlagsData::new();
        let x_bits = self.b.ins().bitcast(types::I64, flags, x);
        let sign_x = self.b.ins().band_imm_u(x_bits, 1 << 63);
        let small_limit = self.c(SMALL);
        let is_small = self.lt(a, small_limit);
        self.b.ins().brif(is_small, small, &[], large, &[]);

        // |x| < SMALL: `trig`'s `small`, quadrant 0.
        self.b.switch_to_block(small);
        self.b.seal_block(small);
        let (s, c) = self.trig_kernels(a, None);
        let s_bits = self.b.ins().bitcast(types::I64, flags, s);
        let s_bits = self.b.ins().bxor(s_bits, sign_x);
        let s = self.b.ins().bitcast(types::F64, flags, s_bits);
        self.b.ins().jump(merge, &[BlockArg::Value(s), BlockArg::Value(c)]);

        self.b.switch_to_block(large);
        self.b.seal_block(large);
        let limit = self.c(LIMIT);
        let inside = self.lt(a, limit);
        self.b.ins().brif(inside, fast, &[], slow, &[]);

        self.b.switch_to_block(slow);
        self.b.seal_block(slow);
        let r = self.call(sin_cos as *const () as usize, &[types::F64], &[types::F64, types::F64], &[x]);
        self.b.ins().jump(merge, &[BlockArg::Value(r[0]), BlockArg::Value(r[1])]);

        // `trig`'s `reduced`. Constants go second: x86 takes them from memory into the
        // operation (so each use has a constant of its own).
        self.b.switch_to_block(fast);
        self.b.seal_block(fast);
        let (two_over_pi, round) = (self.c(TWO_OVER_PI), self.c(ROUND));
        let scaled = self.mul(a, two_over_pi);
        let big = self.add(scaled, round);
        let round = self.c(ROUND);
        let n = self.sub(big, round);
        let p1 = self.c(P1);
        let np1 = self.mul(n, p1);
        let r1 = self.sub(a, np1);
        let p2 = self.c(P2);
        let u = self.mul(n, p2);
        let (r2, e2) = self.two_diff(r1, u);
        let p3 = self.c(P3);
        let np3 = self.mul(n, p3);
        let v = self.sub(np3, e2);
        let (r, r_lo) = self.two_diff(r2, v);
        let (s, c) = self.trig_kernels(r, Some(r_lo));
        // Quadrant n mod 4 from the rounding sum's low bits: odd swaps sine and cosine;
        // the sine is negated in quadrants 2 and 3, the cosine in 1 and 2, and the sine
        // takes x's sign — each a flip of the sign bit.
        let big_bits = self.b.ins().bitcast(types::I64, flags, big);
        let q = self.b.ins().band_imm_u(big_bits, 3);
        let odd = self.b.ins().band_imm_u(q, 1);
        let (sin_q, cos_q) = (self.select(odd, c, s), self.select(odd, s, c));
        let q2 = self.b.ins().band_imm_u(q, 2);
        let sign_s = self.b.ins().ishl_imm_u(q2, 62);
        let q1 = self.b.ins().iadd_imm_u(q, 1);
        let q12 = self.b.ins().band_imm_u(q1, 2);
        let sign_c = self.b.ins().ishl_imm_u(q12, 62);
        let sign_s = self.b.ins().bxor(sign_s, sign_x);
        let sin_bits = self.b.ins().bitcast(types::I64, flags, sin_q);
        let sin_bits = self.b.ins().bxor(sin_bits, sign_s);
        let cos_bits = self.b.ins().bitcast(types::I64, flags, cos_q);
        let cos_bits = self.b.ins().bxor(cos_bits, sign_c);
        let sin = self.b.ins().bitcast(types::F64, flags, sin_bits);
        let cos = self.b.ins().bitcast(types::F64, flags, cos_bits);
        self.b.ins().jump(merge, &[BlockArg::Value(sin), BlockArg::Value(cos)]);

        self.b.switch_to_block(merge);
        self.b.seal_block(merge);
        let out = self.b.block_params(merge);
        (out[0], out[1])
    }
    /// `trig`'s kernels at the reduced argument `r`: `(sin r, cos r)` before the quadrant.
    /// With the reduction's tail `r_lo` as `reduced` computes them,
    /// `r + (r·(z·S) + r_lo·(1 − z/2))` and `1 − (z/2 − (z²·C − r·r_lo))`; without (the
    /// short path, where the tail is +0) as `small` does, `r + r·(z·S)` and
    /// `1 − (z/2 − z²·C)`.
    fn trig_kernels(&mut self, r: Value, r_lo: Option<Value>) -> (Value, Value) {
        use jounce_mbd::trig::{C, S};
        let z = self.mul(r, r);
        let half = self.c(0.5);
        let hz = self.mul(z, half);
        let (ps, pc) = (self.horner(z, &S), self.horner(z, &C));
        let zps = self.mul(z, ps);
        let rzps = self.mul(r, zps);
        let zz = self.mul(z, z);
        let zzpc = self.mul(zz, pc);
        let (s, bracket) = match r_lo {
            None => (self.add(r, rzps), self.sub(hz, zzpc)),
            Some(r_lo) => {
                let one = self.c(1.0);
                let one_hz = self.sub(one, hz);
                let tail = self.mul(r_lo, one_hz);
                let corr = self.add(rzps, tail);
                let rr = self.mul(r, r_lo);
                let inner = self.sub(zzpc, rr);
                (self.add(r, corr), self.sub(hz, inner))
            }
        };
        let one = self.c(1.0);
        (s, self.sub(one, bracket))
    }
    /// `c[0] + z·(c[1] + z·(… + z·c[5]))`, as `trig`'s `polynomials` computes it.
    fn horner(&mut self, z: Value, coeffs: &[f64; 6]) -> Value {
        let mut acc = self.c(coeffs[5]);
        for &ck in coeffs[..5].iter().rev() {
            let zt = self.mul(z, acc);
            let ck = self.c(ck);
            acc = self.add(zt, ck);
        }
        acc
    }
    /// `a − b` and its rounding error, as `trig`'s two-sum computes them.
    fn two_diff(&mut self, a: Value, b: Value) -> (Value, Value) {
        let d = self.sub(a, b);
        let bb = self.sub(d, a);
        let dbb = self.sub(d, bb);
        let hi = self.sub(a, dbb);
        let nb = self.b.ins().fneg(b);
        let lo = self.sub(nb, bb);
        let err = self.add(hi, lo);
        (d, err)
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
        let contacts = model.contacts();
        // The station under contact `c` at `time`. A parameter used on both sides of a
        // call is loaded again after it (each load a slot of its own): a loaded value
        // would be kept on the stack across the call, where an immediate was simply
        // written again.
        let station = |e: &mut Self, c: &jounce_mbd::ContactDef, time: Value| {
            let st = e.pmul(speed, time);
            let x0 = e.p(c.x0);
            e.add(st, x0)
        };
        let raw = self.memoized_roads(model, t, tb, station);
        for (ci, c) in contacts.iter().enumerate() {
            let track = &model.tracks()[c.track];
            let (z, slope) = match (track.profile(), raw[ci]) {
                (&Profile::Sine { amplitude, start, .. }, Some((s, co))) => {
                    let [_, ak] = track.sine_constants();
                    let z = self.pmul(amplitude, s);
                    let sl = self.pmul(ak, co);
                    let xb = station(self, c, tb);
                    let st = self.p(start);
                    let before = self.lt(xb, st);
                    (self.select(before, zero, z), self.select(before, zero, sl))
                }
                (_, Some(zs)) => zs,
                (_, None) => (zero, zero),
            };
            // `slope * speed` in the evaluation: the product commutes exactly.
            let rate = self.pmul(speed, slope);
            anchors[c.anchor] = Some((z, rate));
            if let Some((_, roads)) = self.records {
                self.store(z, roads, 2 * ci);
                self.store(rate, roads, 2 * ci + 1);
            }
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
                    let j = self.pmul(x, ca);
                    let xs = self.pmul(x, sa);
                    let z = self.add(q[dof], xs);
                    let jw = self.mul(j, qd[dof + 1]);
                    let zd = self.add(qd[dof], jw);
                    anchors[anchor] = Some((z, zd));
                    jac[pd.slots[0]] = Some(j);
                }
                Body::Rigid { kinematics, .. } => {
                    let [sa, ca, sp, cp] = trig[b];
                    let xs = self.pmul(x, sa);
                    let z0 = self.add(q[dof], xs);
                    let (z, a, bb) = if kinematics == Kinematics::Exact {
                        let yc = self.pmul(y, ca);
                        let ycs = self.mul(yc, sp);
                        let z = self.add(z0, ycs);
                        let xc = self.pmul(x, ca);
                        let ys = self.pmul(y, sa);
                        let yss = self.mul(ys, sp);
                        let a = self.sub(xc, yss);
                        let bb = self.mul(yc, cp);
                        (z, a, bb)
                    } else {
                        let ysp = self.pmul(y, sp);
                        let z = self.add(z0, ysp);
                        (z, self.p(x), self.p(y))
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
                    let (mut raw, mut v) = (self.cmul(c0, z0), self.cmul(c0, zd0));
                    for &(c, (z, zd)) in &terms[1..] {
                        raw = self.add_term(raw, c, z);
                        v = self.add_term(v, c, zd);
                    }
                    (raw, v)
                }
            };
            let mut f_sum: Option<Value> = None;
            for (k, m) in model.group_members(g).iter().enumerate() {
                let er = self.p(m.e_ref);
                let e = self.sub(raw, er);
                let f = self.law(&m.law, g.members.0 + k, e, v);
                let f = self.cmul(m.scale, f);
                if let Some((fields, _)) = self.records {
                    // `ElementRecord { ext: e, rate: v, force: f, .. }` of the evaluation.
                    for (k, val) in [e, v, f].into_iter().enumerate() {
                        self.store(val, fields, 3 * m.element + k);
                    }
                }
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
                let fc = self.cmul(c, f);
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
        let gravity = self.p(model.gravity());
        for (bi, def) in bodies.iter().enumerate() {
            let o = def.offset;
            // `Body::accelerations_with`: `(f − h)/m`, `h = 0` (exactly `f/m`) but for the
            // exact rigid body's pitch and roll, then `− g` on the heave.
            let (mass, pitch, roll) = match def.body {
                Body::PointMass { mass } => (mass, None, None),
                Body::Planar { mass, i_yy, .. } => (mass, Some((self.p(i_yy), None)), None),
                Body::Rigid { mass, i_xx, i_yy, kinematics: Kinematics::SmallAngle, .. } => {
                    (mass, Some((self.p(i_yy), None)), Some((i_xx, None)))
                }
                Body::Rigid { mass, i_xx, i_yy, i_zz, kinematics: Kinematics::Exact } => {
                    // `Body::mass_h`, operation for operation.
                    let [_, _, sp, cp] = trig[bi];
                    let dm = self.pmul((i_zz - i_yy) * 2.0, sp);
                    let dm = self.mul(dm, cp);
                    let a = self.pmul(i_yy, cp);
                    let a = self.mul(a, cp);
                    let bb = self.pmul(i_zz, sp);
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
            let mv = self.p(mass);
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
                let ix = self.p(ix);
                let a2 = self.b.ins().fdiv(f2, ix);
                self.store(a2, dx, n + o + 2);
            }
        }
    }

    /// What [`Emit::branch_classes`] compares, for each sampled contact: its branch
    /// station (`station` at the branch time, the roads' own operations) and its road's
    /// first and last stations. Taken at the same place in the right-hand side and the
    /// outputs (before the memo is looked at), so that both functions load the parameter
    /// array's slots in one order whichever of them uses them where; pure operations
    /// and loads are placed at their use, so the right-hand side pays for them only
    /// where it computes the roads.
    fn class_inputs(
        &mut self,
        model: &Model,
        tb: Value,
        station: &impl Fn(&mut Self, &jounce_mbd::ContactDef, Value) -> Value,
    ) -> Vec<(usize, [Value; 3])> {
        let mut out = vec![];
        for (k, c) in model.contacts().iter().enumerate() {
            if let Some((first, last)) = model.tracks()[c.track].profile().extent() {
                let xb = station(self, c, tb);
                out.push((k, [xb, self.p(first), self.p(last)]));
            }
        }
        out
    }

    /// Where each sampled contact's branch station lies, as an `i64` of two bits a
    /// contact: 0 before the road's first station, 2 at or past its last, 1 between —
    /// the three cases of [`jounce_mbd::road::Sampled`]'s evaluation, by its own
    /// comparisons (`<` the first, `>=` the last; a NaN station is neither, as there).
    fn branch_classes(&mut self, inputs: &[(usize, [Value; 3])]) -> Value {
        let mut code = self.b.ins().iconst(types::I64, 0);
        let one = self.b.ins().iconst(types::I64, 1);
        for &(k, [xb, first, last]) in inputs {
            let before = self.b.ins().fcmp(FloatCC::LessThan, xb, first);
            let past = self.b.ins().fcmp(FloatCC::GreaterThanOrEqual, xb, last);
            let (before, past) = (self.b.ins().uextend(types::I64, before), self.b.ins().uextend(types::I64, past));
            let class = self.b.ins().isub(one, before);
            let class = self.b.ins().iadd(class, past);
            let class = self.b.ins().ishl_imm_u(class, (2 * k) as i64);
            code = self.b.ins().bor(code, class);
        }
        code
    }

    /// What each contact's road gives before the branch time picks its piece: the
    /// sine's `(sin, cos)` of its argument, another profile's `(height, slope)` (its
    /// callback, which takes the branch time), nothing for a flat road. They depend on
    /// `t` (and for a callback on `t_branch`) only, so they are kept in the workspace's
    /// memo with the times' bits, and an evaluation at the same times reads them back:
    /// RK4's second and third stages share their time, and its fourth is mostly the next
    /// step's first. The same values as computing them, bit for bit (the key is the
    /// times' bits; a memo is one workspace's, which is one model's).
    ///
    /// The outputs also accept values of another branch time where every callback is a
    /// sampled road's: a sampled road's piece is its station's, and the branch time only
    /// says whether the branch station is before the first station, past the last or
    /// between ([`jounce_mbd::road::Sampled`]'s three cases), so values kept with the same
    /// three-way class of every contact's branch station are the values at this branch
    /// time. An output row at the end of a step, pointwise, then reads what the step's
    /// last stage (the same time, the step's midpoint as its branch time) computed, when
    /// its observer is handed the system's memo (`Observer::memo`).
    ///
    /// Memo layout (`f64` slots): `[valid, t, t_branch, classes, a₀, b₀, a₁, b₁, …]`, a
    /// contact's pair at `jounce_mbd::ROAD_MEMO_HEAD + 2·index`; `valid`, the times and the classes (two
    /// bits a sampled contact, [`Emit::branch_classes`]) compared as integers.
    fn memoized_roads(
        &mut self,
        model: &Model,
        t: Value,
        tb: Value,
        station: impl Fn(&mut Self, &jounce_mbd::ContactDef, Value) -> Value,
    ) -> Vec<Option<(Value, Value)>> {
        let contacts = model.contacts();
        let live: Vec<bool> =
            contacts.iter().map(|c| !matches!(model.tracks()[c.track].profile(), Profile::Flat)).collect();
        let n_live = live.iter().filter(|l| **l).count();
        if n_live == 0 {
            return vec![None; contacts.len()];
        }
        let callback = |c: &jounce_mbd::ContactDef| {
            !matches!(model.tracks()[c.track].profile(), Profile::Flat | Profile::Sine { .. })
        };
        let by_branch = contacts.iter().any(callback);
        let by_class = by_branch
            && contacts.len() <= 32
            && contacts
                .iter()
                .filter(|c| callback(c))
                .all(|c| matches!(model.tracks()[c.track].profile(), Profile::Sampled(_)));
        let memo = self.memo;
        let flags = MemFlagsData::trusted();
        let valid = self.b.ins().load(types::I64, flags, memo, 0);
        let kt = self.b.ins().load(types::I64, flags, memo, 8);
        let tbits = self.b.ins().bitcast(types::I64, MemFlagsData::new(), t);
        let one = self.b.ins().iconst(types::I64, 1);
        let is_valid = self.b.ins().icmp(IntCC::Equal, valid, one);
        let same_t = self.b.ins().icmp(IntCC::Equal, kt, tbits);
        let mut hit = self.b.ins().band(is_valid, same_t);
        let tbbits = self.b.ins().bitcast(types::I64, MemFlagsData::new(), tb);
        // The outputs compute the classes before they look (an output row is one
        // evaluation a step); the right-hand side only where it computes the values.
        let class_inputs = if by_class { self.class_inputs(model, tb, &station) } else { vec![] };
        let row_classes = (by_class && self.records.is_some()).then(|| self.branch_classes(&class_inputs));
        if by_branch {
            let ktb = self.b.ins().load(types::I64, flags, memo, 16);
            let mut same = self.b.ins().icmp(IntCC::Equal, ktb, tbbits);
            if let Some(classes) = row_classes {
                let kc = self.b.ins().load(types::I64, flags, memo, 24);
                let same_classes = self.b.ins().icmp(IntCC::Equal, kc, classes);
                same = self.b.ins().bor(same, same_classes);
            }
            hit = self.b.ins().band(hit, same);
        }
        let (hit_block, miss_block, merge) = (self.b.create_block(), self.b.create_block(), self.b.create_block());
        for _ in 0..2 * n_live {
            self.b.append_block_param(merge, types::F64);
        }
        self.b.ins().brif(hit, hit_block, &[], miss_block, &[]);
        // Hit: the memo's values.
        self.b.switch_to_block(hit_block);
        self.b.seal_block(hit_block);
        let mut vals = vec![];
        for (ci, _) in contacts.iter().enumerate().filter(|(ci, _)| live[*ci]) {
            vals.push(self.load(memo, jounce_mbd::ROAD_MEMO_HEAD + 2 * ci));
            vals.push(self.load(memo, jounce_mbd::ROAD_MEMO_HEAD + 1 + 2 * ci));
        }
        let args: Vec<BlockArg> = vals.iter().map(|v| BlockArg::Value(*v)).collect();
        self.b.ins().jump(merge, &args);
        // Miss: compute them, and keep them with the times.
        self.b.switch_to_block(miss_block);
        self.b.seal_block(miss_block);
        let mut vals = vec![];
        for (ci, c) in contacts.iter().enumerate().filter(|(ci, _)| live[*ci]) {
            let track = &model.tracks()[c.track];
            let xs = station(self, c, t);
            let (a, b) = match *track.profile() {
                Profile::Sine { start, .. } => {
                    let [k, _] = track.sine_constants();
                    let st = self.p(start);
                    let d = self.sub(xs, st);
                    let arg = self.pmul(k, d);
                    self.sin_cos(arg)
                }
                _ => {
                    let xb = station(self, c, tb);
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
            self.store(a, memo, jounce_mbd::ROAD_MEMO_HEAD + 2 * ci);
            self.store(b, memo, jounce_mbd::ROAD_MEMO_HEAD + 1 + 2 * ci);
            vals.extend([a, b]);
        }
        if by_class {
            let classes = match row_classes {
                Some(c) => c,
                None => self.branch_classes(&class_inputs),
            };
            self.b.ins().store(flags, classes, memo, 24);
        }
        self.b.ins().store(flags, tbits, memo, 8);
        self.b.ins().store(flags, tbbits, memo, 16);
        self.b.ins().store(flags, one, memo, 0);
        let args: Vec<BlockArg> = vals.iter().map(|v| BlockArg::Value(*v)).collect();
        self.b.ins().jump(merge, &args);
        self.b.switch_to_block(merge);
        self.b.seal_block(merge);
        let params = self.b.block_params(merge).to_vec();
        let mut out = vec![None; contacts.len()];
        let mut k = 0;
        for (ci, l) in live.iter().enumerate() {
            if *l {
                out[ci] = Some((params[k], params[k + 1]));
                k += 2;
            }
        }
        out
    }

    /// `acc + c·z` as the evaluation adds a term; `acc + (−1)·z` is `acc − z` exactly.
    fn add_term(&mut self, acc: Value, c: f64, z: Value) -> Value {
        if c == -1.0 {
            return self.sub(acc, z);
        }
        let cz = self.cmul(c, z);
        self.add(acc, cz)
    }

    /// Member `i`'s law at `(e, v)`, unscaled: the same operations as the law's own
    /// `eval`, or a call to it for the laws not translated here (tables).
    fn law(&mut self, law: &Law, i: usize, e: Value, v: Value) -> Value {
        let zero = self.c(0.0);
        match law {
            // `−k·e`.
            Law::Linear(l) => self.pmul(-l.stiffness, e),
            Law::Damper(d) => self.damper(v, d.compression, d.rebound, d.shape == DamperShape::Quadratic),
            // The law's `sign·k·p` with sign ±1: `(±1·k)·p` is `(±k)·p` exactly.
            Law::Bumper(b) if b.side == BumperSide::Jounce => {
                let ne = self.b.ins().fneg(e);
                let g = self.p(b.gap);
                let p = self.sub(ne, g);
                let p = self.max0(p);
                self.pmul(b.stiffness, p)
            }
            Law::Bumper(b) => {
                let g = self.p(b.gap);
                let p = self.sub(e, g);
                let p = self.max0(p);
                self.pmul(-b.stiffness, p)
            }
            Law::Tire(t) => {
                let ke = self.pmul(-t.stiffness, e);
                let cv = self.pmul(t.damping, v);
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
        let (cc, cr) = (self.p(-compression), self.p(-rebound));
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
