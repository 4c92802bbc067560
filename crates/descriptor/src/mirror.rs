//! How a descriptor changes under a reflection of the shape: a permutation of its columns.
//!
//! A reflection keeps the metric (so every isotropic quantity) and the outward normal, and
//! reverses the tangent planes' sense of rotation: the direction at angle θ from the principal
//! curvature direction becomes the direction at −θ. The anisotropic operator at angle θ of the
//! mirror image is therefore the original's at −θ, and so is every column made from it. With
//! the angles θ_l = lπ/L (or 2lπ/L), −θ_l is θ_{(L−l) mod L} modulo the operator's period:
//! angle blocks l and L − l swap, blocks 0 and L/2 stay.

use crate::config::{DescriptorConfig, DescriptorKind};

/// For every column of the descriptor `cfg` makes, the column that holds its value on the mirror
/// image of the shape: `mirrored[:, c] = original[:, mirror_columns(cfg)[c]]` for every vertex
/// (the mirror image's vertex numbering is the shape's). The identity for the isotropic
/// descriptors (HKS, WKS, SGWS, WFT, DEP), which do not change under a reflection.
pub fn mirror_columns(cfg: &DescriptorConfig) -> Vec<usize> {
    // (repeats of the angle set, L, columns per angle) of the per-angle blocks.
    let (repeats, angles, width) = match cfg.kind {
        DescriptorKind::Asmwd => (cfg.alphas.len(), cfg.angles, cfg.scales.count + 1),
        DescriptorKind::Ahks => (1, cfg.angles, cfg.dimensions / cfg.angles.max(1)),
        DescriptorKind::Awft => (
            cfg.awft.alphas.len(),
            cfg.awft.angles,
            cfg.awft.functions.len() * cfg.awft.taus.len(),
        ),
        DescriptorKind::Hks
        | DescriptorKind::Wks
        | DescriptorKind::Sgws
        | DescriptorKind::Wft
        | DescriptorKind::Dep => {
            return (0..crate::describe::column_count(cfg)).collect();
        }
    };
    let mut out = Vec::with_capacity(repeats * angles * width);
    for r in 0..repeats {
        for l in 0..angles {
            let m = (angles - l) % angles;
            out.extend((0..width).map(|c| (r * angles + m) * width + c));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn asmwd_swaps_the_angle_blocks_l_and_l_minus_l() {
        let cfg = DescriptorConfig::new(DescriptorKind::Asmwd);
        let p = mirror_columns(&cfg);
        assert_eq!(p.len(), 48);
        // Blocks of 6 columns (scaling function and 5 wavelets); L = 8.
        let block = |l: usize| (l * 6..l * 6 + 6).collect::<Vec<_>>();
        assert_eq!(&p[0..6], &block(0)[..]);
        assert_eq!(&p[6..12], &block(7)[..]);
        assert_eq!(&p[24..30], &block(4)[..]);
        assert_eq!(&p[42..48], &block(1)[..]);
        // An involution.
        assert!((0..48).all(|c| p[p[c]] == c));
    }

    #[test]
    fn isotropic_descriptors_are_their_own_mirror_image() {
        for kind in [
            DescriptorKind::Hks,
            DescriptorKind::Wks,
            DescriptorKind::Dep,
        ] {
            let cfg = DescriptorConfig::new(kind);
            let p = mirror_columns(&cfg);
            assert!(p.iter().enumerate().all(|(i, &j)| i == j));
            assert_eq!(p.len(), crate::describe::column_count(&cfg));
        }
    }
}
