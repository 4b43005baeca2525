//! Runtime instruction-set dispatch: which vector instructions the hot
//! loops (BVH node and triangle tests, today; the rasterizer's lanes
//! later) run with.
//!
//! The crate is compiled for the portable baseline (SSE2 on x86-64), and
//! the hot loops are compiled a second and third time inside
//! `#[target_feature]` functions for AVX2 (+FMA) and AVX-512 (F, VL).
//! [`active`] says which of them runs: the one forced by [`force`] (the
//! library setting), else the one `PINHOLE_ISA=baseline|avx2|avx512`
//! names, else the widest the CPU has ([`detected`]). A forced level the
//! CPU lacks is refused by [`force`], and from the environment it is
//! ignored for the detected one (the CLI reports that as an error before
//! it renders, see [`from_env`]). Builds for other architectures have only
//! [`Isa::Baseline`].
//!
//! Every path computes the same IEEE operations in the same order (no
//! fused multiply-add in the ray tests), so every path gives the same
//! hits, bit for bit.

use std::sync::atomic::{AtomicU8, Ordering};

use crate::error::{Error, Result};

/// An instruction-set level of the dispatched loops.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Isa {
    /// The portable build (SSE2 on x86-64, whatever the target has elsewhere).
    #[default]
    Baseline,
    /// x86-64 AVX2 and FMA: 8-wide `f32` vectors.
    Avx2,
    /// x86-64 AVX-512 F and VL: mask registers, 8 and 16 lanes.
    Avx512,
}

crate::named_words!(
    Isa,
    "instruction set",
    [
        ("baseline", Isa::Baseline),
        ("avx2", Isa::Avx2),
        ("avx512", Isa::Avx512),
    ]
);

impl Isa {
    /// True when this CPU can run the level.
    pub fn supported(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                    && std::arch::is_x86_feature_detected!("bmi1")
                    && std::arch::is_x86_feature_detected!("bmi2")
                    && std::arch::is_x86_feature_detected!("lzcnt")
                    && std::arch::is_x86_feature_detected!("popcnt")
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                Isa::Avx2.supported()
                    && std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512vl")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }
}

/// The widest level this CPU supports.
pub fn detected() -> Isa {
    *Isa::ALL
        .iter()
        .rev()
        .find(|i| i.supported())
        .unwrap_or(&Isa::Baseline)
}

/// Every level this CPU supports, narrowest first.
pub fn available() -> Vec<Isa> {
    Isa::ALL.into_iter().filter(|i| i.supported()).collect()
}

/// The level `PINHOLE_ISA` names: `Ok(None)` when it is unset or empty,
/// an error naming the variable when its value is not a level or names one
/// this CPU lacks.
pub fn from_env() -> Result<Option<Isa>> {
    let Ok(v) = std::env::var("PINHOLE_ISA") else {
        return Ok(None);
    };
    if v.trim().is_empty() {
        return Ok(None);
    }
    let isa: Isa = v.trim().parse().map_err(|e: String| Error::Setting {
        name: "PINHOLE_ISA",
        message: e,
    })?;
    if !isa.supported() {
        return Err(Error::Setting {
            name: "PINHOLE_ISA",
            message: format!(
                "this CPU cannot run {isa} (it has: {})",
                names(&available())
            ),
        });
    }
    Ok(Some(isa))
}

fn names(v: &[Isa]) -> String {
    v.iter().map(|i| i.name()).collect::<Vec<_>>().join(", ")
}

/// 0: not decided yet; else `1 + Isa as u8`.
static ACTIVE: AtomicU8 = AtomicU8::new(0);

fn encode(i: Isa) -> u8 {
    1 + i as u8
}

fn decode(v: u8) -> Isa {
    Isa::ALL[usize::from(v - 1)]
}

/// The level the dispatched loops run with (decided once, see the module
/// notes; [`force`] changes it).
#[inline]
pub fn active() -> Isa {
    let v = ACTIVE.load(Ordering::Relaxed);
    if v != 0 {
        return decode(v);
    }
    let isa = from_env().ok().flatten().unwrap_or_else(detected);
    ACTIVE.store(encode(isa), Ordering::Relaxed);
    isa
}

/// Forces the level of the whole process (`None`: back to the environment
/// or the detected one). Fails with [`Error::Setting`] for a level this
/// CPU lacks. Queries already running finish with the level they started
/// with; every level gives the same answers.
pub fn force(isa: Option<Isa>) -> Result<()> {
    match isa {
        Some(i) if !i.supported() => Err(Error::Setting {
            name: "isa",
            message: format!("this CPU cannot run {i} (it has: {})", names(&available())),
        }),
        Some(i) => {
            ACTIVE.store(encode(i), Ordering::Relaxed);
            Ok(())
        }
        None => {
            let isa = from_env().ok().flatten().unwrap_or_else(detected);
            ACTIVE.store(encode(isa), Ordering::Relaxed);
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_and_support() {
        assert_eq!("avx2".parse::<Isa>(), Ok(Isa::Avx2));
        assert!("sse9".parse::<Isa>().is_err());
        assert!(Isa::Baseline.supported());
        assert!(detected().supported());
        assert_eq!(available().last(), Some(&detected()));
        // AVX-512 here implies AVX2 (the dispatch assumes it).
        assert!(!Isa::Avx512.supported() || Isa::Avx2.supported());
    }
}
