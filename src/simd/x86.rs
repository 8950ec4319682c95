//! The x86_64 tokens: each made only after run-time detection found its
//! features, and each entering a `#[target_feature]` root in `vectorize`.

use super::{InstructionSet, PairMath, Simd, WithSimd};
use std::arch::x86_64::{__m128i, _mm_mulhrs_epi16};

/// SSE4.1 (with SSSE3's `pmulhrsw` and `pshufb`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sse41(());

/// AVX2 with FMA, BMI1, BMI2 and LZCNT (x86-64-v3).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx2(());

/// AVX-512 F and BW on top of [`Avx2`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx512(());

/// AVX-512 VNNI on top of [`Avx512`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Avx512Vnni(());

macro_rules! detected {
    ($($f:tt),*) => { true $(&& std::arch::is_x86_feature_detected!($f))* };
}

impl Sse41 {
    /// The token, when the CPU has SSE4.1.
    #[inline]
    pub(crate) fn new() -> Option<Self> {
        detected!("sse4.1").then_some(Self(()))
    }
}

impl Avx2 {
    /// The token, when the CPU has x86-64-v3's AVX2, FMA, BMI1/2, LZCNT.
    #[inline]
    pub(crate) fn new() -> Option<Self> {
        detected!("sse4.1", "avx2", "fma", "bmi1", "bmi2", "lzcnt").then_some(Self(()))
    }
}

impl Avx512 {
    /// The token, when the CPU has AVX-512 F and BW besides [`Avx2`].
    #[inline]
    pub(crate) fn new() -> Option<Self> {
        Avx2::new().and_then(|_| detected!("avx512f", "avx512bw").then_some(Self(())))
    }
}

impl Avx512Vnni {
    /// The token, when the CPU has AVX-512 VNNI besides [`Avx512`].
    #[inline]
    pub(crate) fn new() -> Option<Self> {
        Avx512::new().and_then(|_| detected!("avx512vnni").then_some(Self(())))
    }
}

// Each root runs `op.with_simd` (inline(always)) compiled with the set's
// features. The AVX-512 sets' roots enable AVX2 only: their tile loops stay
// eight-lane code, and the sixteen-lane groups enter their own AVX-512
// functions through the token's `avx512()` proof, the arrangement the
// earlier AVX-512 measurements were made with.

#[target_feature(enable = "sse4.1")]
fn sse41_root<Op: WithSimd, S: Simd>(s: S, op: Op) -> Op::Output {
    op.with_simd(s)
}

#[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt")]
fn avx2_root<Op: WithSimd, S: Simd>(s: S, op: Op) -> Op::Output {
    op.with_simd(s)
}

/// `pmulhrsw` (SSSE3).
impl PairMath for Sse41 {
    #[inline(always)]
    fn mulhrs(x: __m128i, w: __m128i) -> __m128i {
        // SAFETY: only instantiated through `S::Pair` of a token proving
        // SSE4.1 (see `PairMath`); a value operation.
        unsafe { _mm_mulhrs_epi16(x, w) }
    }
}

/// The `Simd` impl of a token: its set, its root, and the proof of each set
/// it includes (`None` for the sets beyond it).
macro_rules! token {
    ($t:ident, $set:ident, $root:ident, [$($proof:ident: $val:expr),*]) => {
        impl Simd for $t {
            const SET: InstructionSet = InstructionSet::$set;
            type Pair = Sse41;
            #[inline(always)]
            fn lanes(self) -> super::Lanes {
                super::Lanes::$set(self)
            }
            #[inline(always)]
            fn vectorize<Op: WithSimd>(self, op: Op) -> Op::Output {
                // SAFETY: the token exists only where the CPU has the root's features.
                unsafe { $root(self, op) }
            }
            $(
                #[inline(always)]
                fn $proof(self) -> Option<proof_type!($proof)> {
                    $val
                }
            )*
        }
    };
}

macro_rules! proof_type {
    (sse41) => { Sse41 };
    (avx2) => { Avx2 };
    (avx512) => { Avx512 };
    (vnni) => { Avx512Vnni };
}

token!(Sse41, Sse41, sse41_root, [sse41: Some(Sse41(())), avx2: None, avx512: None, vnni: None]);
token!(Avx2, Avx2, avx2_root, [sse41: Some(Sse41(())), avx2: Some(Avx2(())), avx512: None, vnni: None]);
token!(Avx512, Avx512, avx2_root, [sse41: Some(Sse41(())), avx2: Some(Avx2(())), avx512: Some(Avx512(())), vnni: None]);
token!(
    Avx512Vnni,
    Avx512Vnni,
    avx2_root,
    [sse41: Some(Sse41(())), avx2: Some(Avx2(())), avx512: Some(Avx512(())), vnni: Some(Avx512Vnni(()))]
);
