//! Several networks of one shape playing as one: the mean of their Q-values, written exactly as a
//! single network `K` times as wide (each member's hidden layers a block on the diagonal, the
//! output layers averaging the members'), so that everything that plays, evaluates, publishes or
//! loads one network takes an ensemble unchanged.

use crate::network::{QNetwork, Shape};

/// The shape of `count` members of `member`'s shape played as one.
pub fn composed_shape(member: Shape, count: usize) -> Shape {
    Shape { hidden_units: member.hidden_units * count as i64, ..member }
}

/// The network whose Q-values are the mean of the members' (all of one shape), on the first
/// member's device.
pub fn compose(members: &[&QNetwork]) -> QNetwork {
    let first = members.first().expect("at least one member");
    let mut composed =
        QNetwork::zeros(composed_shape(first.shape(), members.len()), first.device());
    compose_into(members, &mut composed);
    composed
}

/// `compose` into a network of the composed shape.
pub fn compose_into(members: &[&QNetwork], composed: &mut QNetwork) {
    let shape = members[0].shape();
    assert!(members.iter().all(|m| m.shape() == shape), "members of one shape");
    assert_eq!(composed.shape(), composed_shape(shape, members.len()), "the composed shape");
    let count = members.len();
    let flats: Vec<Vec<f32>> = members.iter().map(|m| m.to_flat_vec()).collect();
    let mut out = Vec::with_capacity(composed.shape().parameter_count() as usize);
    for (slot, whole) in members[0].layout().iter().zip(composed.layout()) {
        let part =
            |k: usize| &flats[k][slot.offset as usize..(slot.offset + slot.numel()) as usize];
        match (slot.shape.as_slice(), whole.shape.as_slice()) {
            // An output layer's weights: every member's inputs side by side, each a 1/K share.
            (&[rows, cols], &[whole_rows, _]) if rows == whole_rows => {
                for row in 0..rows as usize {
                    for k in 0..count {
                        let values = &part(k)[row * cols as usize..(row + 1) * cols as usize];
                        out.extend(values.iter().map(|v| v / count as f32));
                    }
                }
            }
            // The first layer's weights: every member's units stacked over the same inputs.
            (&[_, cols], &[_, whole_cols]) if cols == whole_cols => {
                (0..count).for_each(|k| out.extend_from_slice(part(k)));
            }
            // A hidden layer's weights: each member's block on the diagonal, zeros elsewhere.
            (&[rows, cols], &[_, whole_cols]) => {
                let (rows, cols) = (rows as usize, cols as usize);
                for k in 0..count {
                    for row in 0..rows {
                        let start = out.len();
                        out.resize(start + whole_cols as usize, 0.0);
                        out[start + k * cols..start + (k + 1) * cols]
                            .copy_from_slice(&part(k)[row * cols..(row + 1) * cols]);
                    }
                }
            }
            // An output bias: the members' mean.
            (&[units], &[whole_units]) if units == whole_units => {
                out.extend(
                    (0..units as usize)
                        .map(|i| (0..count).map(|k| part(k)[i]).sum::<f32>() / count as f32),
                );
            }
            // A hidden bias: every member's, one after another.
            (&[_], &[_]) => (0..count).for_each(|k| out.extend_from_slice(part(k))),
            (member, whole) => panic!("no composition of {member:?} into {whole:?}"),
        }
    }
    composed.load_flat(&out).expect("finite members give finite parameters");
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::q_values;
    use crate::network::Architecture;
    use tennis_sim::OBSERVATION_SIZE;

    #[test]
    fn the_composed_network_plays_the_members_mean() {
        for architecture in Architecture::ALL {
            let shape = Shape { architecture, hidden_units: 16 };
            let members: Vec<QNetwork> =
                (0..3).map(|seed| QNetwork::new(shape, seed, tch::Device::Cpu)).collect();
            let refs: Vec<&QNetwork> = members.iter().collect();
            let composed = compose(&refs);
            assert_eq!(composed.shape(), Shape { architecture, hidden_units: 48 });
            let observations: Vec<f32> =
                (0..5 * OBSERVATION_SIZE).map(|i| ((i * 37 % 101) as f32 / 101.0) - 0.3).collect();
            let each: Vec<Vec<f32>> = members.iter().map(|m| q_values(m, &observations)).collect();
            let mean: Vec<f32> =
                (0..each[0].len()).map(|i| each.iter().map(|q| q[i]).sum::<f32>() / 3.0).collect();
            // Both of the network's forward passes: the CPU kernels and libtorch's.
            for got in [q_values(&composed, &observations), composed.q_values(&observations)] {
                for (g, m) in got.iter().zip(&mean) {
                    assert!((g - m).abs() < 1e-5, "{architecture:?}: {g} against the mean {m}");
                }
            }
        }
    }

    #[test]
    fn one_member_composes_to_itself() {
        let member = QNetwork::new(Shape::paper(Architecture::PointDueling), 4, tch::Device::Cpu);
        assert_eq!(compose(&[&member]).to_flat_vec(), member.to_flat_vec());
    }
}
