//! The lane layer: which instruction set the fast paths run on, as a
//! value chosen once per draw.
//!
//! [`InstructionSet`] is the public choice (`Auto`, or one set forced for
//! tests and benchmarks). It resolves, once per draw, into a `Lanes`: a
//! token type per set (`Portable`, and on x86_64 `Sse41`, `Avx2`,
//! `Avx512`, `Avx512Vnni`) that can only be made after run-time
//! detection found the CPU has the set, so the token itself is the proof
//! the `unsafe` intrinsic code relies on. Asking for a set the CPU lacks
//! is an error, never a silent substitute.
//!
//! `Lanes::dispatch` enters one `#[target_feature]` root per set and
//! hands the token to a `WithSimd` operation, whose generic body is
//! inlined into that root, so the same source is compiled once per set
//! (the way pulp's `Arch::dispatch` does it). Every set is compiled
//! whatever the build's target CPU, so a crate that depends on texrast
//! with default flags runs the same vector paths as this repository.
//!
//! Inside a root, kernels are written once over `Vector` (vector.rs):
//! the lane operations they use, implemented per set (sse41.rs, avx2.rs,
//! avx512.rs) and made from the set's token (`Sse41::v4`, `Avx2::v8`,
//! `Avx512::v16`).

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// An instruction set for the fast paths (RGBA8 fixed point and the
/// vector groups). Every set gives the same bits; only speed differs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum InstructionSet {
    /// The widest set this CPU runs (the default).
    #[default]
    Auto,
    /// No vector code beyond the build's baseline: the scalar fixed-point
    /// filters (what a CPU without SSE4.1, or a non-x86 one, runs).
    Portable,
    /// SSE4.1 (x86-64-v2): four-lane groups.
    Sse41,
    /// AVX2 with FMA, BMI1/2 and LZCNT (x86-64-v3): eight-lane groups.
    Avx2,
    /// AVX-512 F and BW: sixteen-lane groups, without VNNI even where the
    /// CPU has it.
    Avx512,
    /// AVX-512 F, BW and VNNI (`vpdpwssd` dot products).
    Avx512Vnni,
}

impl InstructionSet {
    /// Every concrete set, narrowest first.
    pub const CONCRETE: [Self; 5] = [Self::Portable, Self::Sse41, Self::Avx2, Self::Avx512, Self::Avx512Vnni];

    /// Whether this CPU runs the set (`Auto` always resolves).
    pub fn is_available(self) -> bool {
        self.resolve().is_ok()
    }

    /// The widest set this CPU runs.
    pub fn detect() -> Self {
        Lanes::widest().set()
    }

    /// The set `Auto` stands for on this CPU, or the forced set itself;
    /// an error naming the set when the CPU lacks it.
    pub fn resolved(self) -> Result<Self> {
        self.resolve().map(Lanes::set)
    }

    /// The token for this set on this CPU.
    pub(crate) fn resolve(self) -> Result<Lanes> {
        let lacking = || Error::InvalidTarget(format!("instruction set {self} is not available on this CPU"));
        #[cfg(target_arch = "x86_64")]
        {
            Ok(match self {
                Self::Auto => Lanes::widest(),
                Self::Portable => Lanes::Portable(Portable),
                Self::Sse41 => Lanes::Sse41(Sse41::new().ok_or_else(lacking)?),
                Self::Avx2 => Lanes::Avx2(Avx2::new().ok_or_else(lacking)?),
                Self::Avx512 => Lanes::Avx512(Avx512::new().ok_or_else(lacking)?),
                Self::Avx512Vnni => Lanes::Avx512Vnni(Avx512Vnni::new().ok_or_else(lacking)?),
            })
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            match self {
                Self::Auto | Self::Portable => Ok(Lanes::Portable(Portable)),
                _ => Err(lacking()),
            }
        }
    }
}

impl fmt::Display for InstructionSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Auto => "auto",
            Self::Portable => "portable",
            Self::Sse41 => "sse4.1",
            Self::Avx2 => "avx2",
            Self::Avx512 => "avx512",
            Self::Avx512Vnni => "avx512vnni",
        })
    }
}

impl FromStr for InstructionSet {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        [Self::Auto].into_iter().chain(Self::CONCRETE).find(|set| set.to_string() == s).ok_or_else(|| {
            Error::InvalidTarget(format!(
                "unknown instruction set '{s}' (expected auto, portable, sse4.1, avx2, avx512 or avx512vnni)"
            ))
        })
    }
}

/// A resolved instruction set: the token of a set the CPU has.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Lanes {
    Portable(Portable),
    #[cfg(target_arch = "x86_64")]
    Sse41(Sse41),
    #[cfg(target_arch = "x86_64")]
    Avx2(Avx2),
    #[cfg(target_arch = "x86_64")]
    Avx512(Avx512),
    #[cfg(target_arch = "x86_64")]
    Avx512Vnni(Avx512Vnni),
}

impl Lanes {
    /// The widest set this CPU has.
    pub(crate) fn widest() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(t) = Avx512Vnni::new() {
                return Self::Avx512Vnni(t);
            }
            if let Some(t) = Avx512::new() {
                return Self::Avx512(t);
            }
            if let Some(t) = Avx2::new() {
                return Self::Avx2(t);
            }
            if let Some(t) = Sse41::new() {
                return Self::Sse41(t);
            }
        }
        Self::Portable(Portable)
    }

    /// The set this token stands for.
    pub(crate) fn set(self) -> InstructionSet {
        match self {
            Self::Portable(_) => InstructionSet::Portable,
            #[cfg(target_arch = "x86_64")]
            Self::Sse41(_) => InstructionSet::Sse41,
            #[cfg(target_arch = "x86_64")]
            Self::Avx2(_) => InstructionSet::Avx2,
            #[cfg(target_arch = "x86_64")]
            Self::Avx512(_) => InstructionSet::Avx512,
            #[cfg(target_arch = "x86_64")]
            Self::Avx512Vnni(_) => InstructionSet::Avx512Vnni,
        }
    }

    /// Runs `op` compiled for this set (one match per draw or batch).
    #[inline]
    pub(crate) fn dispatch<Op: WithSimd>(self, op: Op) -> Op::Output {
        match self {
            Self::Portable(s) => s.vectorize(op),
            #[cfg(target_arch = "x86_64")]
            Self::Sse41(s) => s.vectorize(op),
            #[cfg(target_arch = "x86_64")]
            Self::Avx2(s) => s.vectorize(op),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512(s) => s.vectorize(op),
            #[cfg(target_arch = "x86_64")]
            Self::Avx512Vnni(s) => s.vectorize(op),
        }
    }
}

/// Code written once over the instruction set, run by [`Lanes::dispatch`]
/// inside the set's `#[target_feature]` root. Implementations mark
/// `with_simd` `#[inline(always)]` so its body is compiled into the root.
pub(crate) trait WithSimd {
    /// What the operation returns.
    type Output;
    /// The operation with the set's token.
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output;
}

/// An instruction set's token. Each capability accessor answers the proof
/// token of a narrower set this one includes (`None` where it does not), so
/// generic code branches on them at compile time: for a given `S` every
/// accessor is a constant.
pub(crate) trait Simd: Copy + Send + Sync + fmt::Debug + 'static {
    /// The set this token proves.
    const SET: InstructionSet;
    /// The 16-bit lane arithmetic of the scalar fixed-point filters in
    /// this set's roots (`pmulhrsw` itself from SSSE3 on).
    type Pair: PairMath;
    /// The token as a value (to hand on through a trait object).
    fn lanes(self) -> Lanes;
    /// Runs `op` in a function compiled with this set's features.
    fn vectorize<Op: WithSimd>(self, op: Op) -> Op::Output;
    /// SSE4.1, where this set includes it.
    #[cfg(target_arch = "x86_64")]
    fn sse41(self) -> Option<Sse41>;
    /// AVX2, where this set includes it.
    #[cfg(target_arch = "x86_64")]
    fn avx2(self) -> Option<Avx2>;
    /// AVX-512 F and BW, where this set includes them.
    #[cfg(target_arch = "x86_64")]
    fn avx512(self) -> Option<Avx512>;
    /// AVX-512 VNNI, where this set includes it.
    #[cfg(target_arch = "x86_64")]
    fn vnni(self) -> Option<Avx512Vnni>;
}

/// The build's baseline: no run-time features.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Simd for Portable {
    const SET: InstructionSet = InstructionSet::Portable;
    type Pair = Portable;
    #[inline(always)]
    fn lanes(self) -> Lanes {
        Lanes::Portable(self)
    }
    #[inline(always)]
    fn vectorize<Op: WithSimd>(self, op: Op) -> Op::Output {
        op.with_simd(self)
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn sse41(self) -> Option<Sse41> {
        None
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn avx2(self) -> Option<Avx2> {
        None
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn avx512(self) -> Option<Avx512> {
        None
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn vnni(self) -> Option<Avx512Vnni> {
        None
    }
}

/// The one operation of the scalar fixed-point filters' two-texel values
/// (`sampler::fixed::TexelPair`) that differs between sets: the rounding
/// high product `(x * w + 2^14) >> 15` per i16 lane, wrapping to 16 bits.
/// Implemented by the tokens themselves; a `TexelPair<Sse41>` is only made
/// by code that holds an [`Sse41`] proof (through `S::Pair`).
pub(crate) trait PairMath: Copy + Send + Sync + 'static {
    /// `pmulhrsw` on eight i16 lanes.
    #[cfg(target_arch = "x86_64")]
    fn mulhrs(x: std::arch::x86_64::__m128i, w: std::arch::x86_64::__m128i) -> std::arch::x86_64::__m128i;
}

/// SSE2 only (the x86_64 baseline), from the high and low products: with
/// `p = hi * 2^16 + lo` (`lo` unsigned), `(p + 2^14) >> 15` is
/// `2 hi + ((lo + 2^14) >> 15)`, and the carry term is `((lo >> 14) + 1) >> 1`
/// (0, 1, 1, 2 for the four quarters of `lo`).
impl PairMath for Portable {
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn mulhrs(x: std::arch::x86_64::__m128i, w: std::arch::x86_64::__m128i) -> std::arch::x86_64::__m128i {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 value operations (the x86_64 baseline).
        unsafe {
            let hi = _mm_mulhi_epi16(x, w);
            let quarter = _mm_srli_epi16(_mm_mullo_epi16(x, w), 14);
            let carry = _mm_srli_epi16(_mm_add_epi16(quarter, _mm_set1_epi16(1)), 1);
            _mm_add_epi16(_mm_add_epi16(hi, hi), carry)
        }
    }
}

mod vector;
// Only x86_64 implements Vector so far (the portable path is scalar).
#[cfg_attr(not(target_arch = "x86_64"), allow(unused_imports))]
pub(crate) use vector::{BYTE_SHIFT, PAIR, Vector};

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(target_arch = "x86_64")]
pub(crate) mod sse2;
#[cfg(target_arch = "x86_64")]
mod sse41;
#[cfg(target_arch = "x86_64")]
mod x86;
#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{Avx2, Avx512, Avx512Vnni, Sse41};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_are_named() {
        for set in [InstructionSet::Auto].into_iter().chain(InstructionSet::CONCRETE) {
            assert_eq!(set.to_string().parse::<InstructionSet>().unwrap(), set);
        }
        let e = "avx3".parse::<InstructionSet>().unwrap_err().to_string();
        assert!(e.contains("avx3") && e.contains("avx512vnni"), "{e}");
    }

    #[test]
    fn auto_resolves_to_the_widest_available_set() {
        let widest = InstructionSet::detect();
        assert_eq!(InstructionSet::Auto.resolved().unwrap(), widest);
        assert!(widest.is_available());
        // Every set up to the widest is available, none beyond it.
        let at = InstructionSet::CONCRETE.iter().position(|&s| s == widest).unwrap();
        for (i, set) in InstructionSet::CONCRETE.into_iter().enumerate() {
            if set == InstructionSet::Avx512 && widest == InstructionSet::Avx512Vnni {
                assert!(set.is_available());
                continue;
            }
            assert_eq!(set.is_available(), i <= at, "{set}");
        }
    }

    #[test]
    fn a_set_the_cpu_lacks_is_an_error_naming_it() {
        for set in InstructionSet::CONCRETE {
            match set.resolved() {
                Ok(got) => assert_eq!(got, set),
                Err(e) => assert!(e.to_string().contains(&set.to_string()), "{e}"),
            }
        }
    }

    struct Which;
    impl WithSimd for Which {
        type Output = InstructionSet;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _: S) -> InstructionSet {
            S::SET
        }
    }

    /// The SSE2 form of `pmulhrsw` (the portable root's) against the
    /// instruction and the formula, over a spread of values and weights.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_sse2_mulhrs_equals_pmulhrsw() {
        use std::arch::x86_64::*;
        Sse41::new().expect("an x86_64 test machine has SSE4.1");
        let lane = |f: fn(__m128i, __m128i) -> __m128i, x: i16, w: i16| {
            // SAFETY: SSE2 value operations; pmulhrsw checked above.
            unsafe { _mm_extract_epi16::<0>(f(_mm_set1_epi16(x), _mm_set1_epi16(w))) as i16 }
        };
        let xs = (-32768..=32767i32).step_by(97).chain([-32768, -32767, -1, 0, 1, 32767]);
        for x in xs {
            for w in (-32768..=32767i32).step_by(61).chain([-32768, 0, 1, 16384, 32767]) {
                let (x, w) = (x as i16, w as i16);
                let sse2 = lane(<Portable as PairMath>::mulhrs, x, w);
                assert_eq!(sse2, lane(<Sse41 as PairMath>::mulhrs, x, w), "{x} * {w}");
                assert_eq!(sse2, ((x as i32 * w as i32 + (1 << 14)) >> 15) as i16, "{x} * {w}");
            }
        }
    }

    #[test]
    fn dispatch_runs_the_resolved_set() {
        for set in InstructionSet::CONCRETE {
            if let Ok(lanes) = set.resolve() {
                assert_eq!(lanes.dispatch(Which), set);
            }
        }
    }
}
