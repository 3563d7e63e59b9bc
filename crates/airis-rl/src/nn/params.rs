//! A module's float parameters as flat `f32` vectors, for exact checkpoints of
//! networks that burn's recorders do not cover (the off-policy learners' actors,
//! critics and their targets).
//!
//! Implementation details:
//! 1. Parameters are visited in the module's fixed structural order; each becomes
//!    one `Vec<f32>` of its elements in row-major order.
//! 2. Loading checks the number of parameters and each one's length against the
//!    module before it changes anything, and keeps each parameter's id, device and
//!    whether it tracks gradients, so an optimiser's state still matches.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::tensor::{Tensor, TensorData};

fn data_f32(t: TensorData) -> Result<Vec<f32>, String> {
    t.convert::<f32>().try_into_vec::<f32>().map_err(|e| format!("parameter data are not f32: {e:?}"))
}

/// Every float parameter of `m`, flattened, in visiting order; or the first
/// parameter whose data could not be read as `f32` (never an empty vector in its
/// place).
pub fn flatten<M: Module>(m: &M) -> Result<Vec<Vec<f32>>, String> {
    struct Collect(Vec<Vec<f32>>, Option<String>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
            match data_f32(p.val().inner().into_data()) {
                Ok(v) => self.0.push(v),
                Err(e) => {
                    let at = self.0.len();
                    self.1.get_or_insert(format!("parameter {at}: {e}"));
                }
            }
        }
    }
    let mut c = Collect(Vec::new(), None);
    m.visit(&mut c);
    match c.1 {
        Some(e) => Err(e),
        None => Ok(c.0),
    }
}

/// Replaces every float parameter of `m` by `data` (as [`flatten`] wrote it), or
/// says which parameter does not fit.
pub fn load<M: Module>(m: M, data: Vec<Vec<f32>>) -> Result<M, String> {
    let lens: Vec<usize> = flatten(&m)?.iter().map(Vec::len).collect();
    if lens.len() != data.len() {
        return Err(format!("{} parameter tensors, the network has {}", data.len(), lens.len()));
    }
    if let Some(i) = (0..lens.len()).find(|&i| lens[i] != data[i].len()) {
        return Err(format!("parameter {i} has {} values, the network needs {}", data[i].len(), lens[i]));
    }
    struct Put(std::vec::IntoIter<Vec<f32>>);
    impl ModuleMapper for Put {
        fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
            let Some(w) = self.0.next() else { return param };
            let (id, tensor, mapper) = param.consume();
            let require_grad = tensor.is_require_grad();
            let (device, shape) = (tensor.device(), tensor.shape());
            let t = Tensor::<D>::from_data(TensorData::new(w, shape), &device);
            let t = if require_grad { t.require_grad() } else { t };
            Param::from_mapped_value(id, t, mapper)
        }
    }
    Ok(m.map(&mut Put(data.into_iter())))
}
