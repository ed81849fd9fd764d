//! Adagrad (tch has none) with PyTorch's update rule, and the StepLR schedule.
use tch::Tensor;

/// Adagrad over a fixed set of parameters: `sum += g²; p -= lr · g / (√sum + eps)`.
///
/// The accumulators of all parameters are one flat tensor and the update is computed on the
/// concatenated gradients: a handful of ops per step instead of five per parameter (the
/// step is op-bound: the parameters are small).
pub struct Adagrad {
    params: Vec<Tensor>,
    sum: Tensor,
    eps: f64,
}

impl Adagrad {
    /// PyTorch's default epsilon.
    pub const EPS: f64 = 1e-10;

    /// An optimiser over `params` with zero initial accumulators.
    pub fn new(params: Vec<Tensor>) -> Self {
        let total: i64 = params.iter().map(Tensor::numel).sum::<usize>() as i64;
        let (kind, device) = params
            .first()
            .map_or((tch::Kind::Float, tch::Device::Cpu), |p| {
                (p.kind(), p.device())
            });
        Adagrad {
            sum: Tensor::zeros([total], (kind, device)),
            params,
            eps: Self::EPS,
        }
    }

    /// The accumulated squared gradients, flat, in parameter order (saved with a model so
    /// that a warm start continues the same optimiser).
    pub fn state(&self) -> &Tensor {
        &self.sum
    }

    /// Restores accumulators saved by [`Adagrad::state`]; they must have this optimiser's size.
    pub fn set_state(&mut self, sum: &Tensor) -> Result<(), String> {
        if sum.size() != self.sum.size() {
            return Err(format!(
                "optimiser state has {:?} values, this network {:?}",
                sum.size(),
                self.sum.size()
            ));
        }
        tch::no_grad(|| self.sum.copy_(&sum.to(self.sum.device())));
        Ok(())
    }

    /// Clears every parameter's gradient.
    pub fn zero_grad(&mut self) {
        for p in &mut self.params {
            p.zero_grad();
        }
    }

    /// One update with learning rate `lr` (a parameter without a gradient counts as 0).
    pub fn step(&mut self, lr: f64) {
        tch::no_grad(|| {
            let grads: Vec<Tensor> = self
                .params
                .iter()
                .map(|p| {
                    let g = p.grad();
                    if g.defined() {
                        g.reshape([-1])
                    } else {
                        p.zeros_like().reshape([-1])
                    }
                })
                .collect();
            let g = Tensor::cat(&grads, 0);
            let _ = self.sum.addcmul_(&g, &g);
            let update = g * -lr / (self.sum.sqrt() + self.eps);
            let mut offset = 0;
            for p in self.params.iter_mut() {
                let n = p.numel() as i64;
                let _ = p.g_add_(&update.narrow(0, offset, n).view_as(p));
                offset += n;
            }
        });
    }
}

/// StepLR: the learning rate after `step` optimiser steps, halving (γ) every `step_size`.
pub fn step_lr(base: f64, gamma: f64, step_size: u64, step: u64) -> f64 {
    base * gamma.powi((step / step_size.max(1)) as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_closed_form_on_a_quadratic() {
        // f(p) = p² from p = 3, lr 0.5: after the first step sum = 36, p = 3 − 0.5·6/6.
        let p = Tensor::from_slice(&[3.0f32]).set_requires_grad(true);
        let mut opt = Adagrad::new(vec![p.shallow_clone()]);
        let loss = (&p * &p).sum(tch::Kind::Float);
        loss.backward();
        opt.step(0.5);
        opt.zero_grad();
        assert!((p.double_value(&[0]) - 2.5).abs() < 1e-6);
        let loss = (&p * &p).sum(tch::Kind::Float);
        loss.backward();
        opt.step(0.5);
        // g = 5, sum = 61, p = 2.5 − 0.5·5/√61.
        let expected = 2.5 - 0.5 * 5.0 / 61f64.sqrt();
        assert!((p.double_value(&[0]) - expected).abs() < 1e-5);
    }

    #[test]
    fn step_lr_halves_every_step_size() {
        assert_eq!(step_lr(0.02, 0.5, 1000, 0), 0.02);
        assert_eq!(step_lr(0.02, 0.5, 1000, 999), 0.02);
        assert_eq!(step_lr(0.02, 0.5, 1000, 1000), 0.01);
        assert_eq!(step_lr(0.02, 0.5, 1000, 2500), 0.005);
    }
}
