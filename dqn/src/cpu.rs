//! The CPU's view of the networks' buffers: a float tensor's storage as a slice, tensors copied
//! out to CPU floats, and the flush of subnormal floats that every pass through a network sets.

use tch::{Device, Kind, Tensor};

/// A CPU float tensor's storage as a mutable slice.
///
/// # Safety
/// No other slice or tensor operation may touch the tensor's storage while the slice lives. (A
/// tensor is a handle to storage that libtorch itself mutates through shared handles, hence a
/// mutable slice from a shared reference.)
#[allow(clippy::mut_from_ref)]
pub(crate) unsafe fn cpu_slice(tensor: &Tensor) -> &mut [f32] {
    assert!(
        tensor.device() == Device::Cpu && tensor.kind() == Kind::Float && tensor.is_contiguous(),
        "a contiguous float tensor on the CPU"
    );
    let len = tensor.numel();
    // SAFETY: the storage holds `len` contiguous floats; exclusivity is the caller's promise.
    unsafe { std::slice::from_raw_parts_mut(tensor.data_ptr() as *mut f32, len) }
}

/// A float tensor's elements, flattened, in CPU memory.
pub fn cpu_floats(tensor: &Tensor) -> Vec<f32> {
    Vec::<f32>::try_from(tensor.detach().to_device(Device::Cpu).flatten(0, -1))
        .expect("a float tensor")
}

/// Treats subnormal floats as zero on the calling thread, as `torch.set_flush_denormal(True)`
/// does. As training converges, Adam's second moments and some gradients sink into the subnormal
/// range, where x86 arithmetic is many times slower; the values flushed are below 1.2e-38. Every
/// pass through a network sets it, so results never depend on which thread ran first.
pub fn flush_denormals_on_this_thread() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: setting the flush-to-zero (bit 15) and denormals-are-zero (bit 6) flags of MXCSR
    // changes only how subnormal results and inputs are rounded.
    #[allow(deprecated)]
    unsafe {
        use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
        _mm_setcsr(_mm_getcsr() | 0x8040);
    }
}
