//! A one-entry memo of a pure function: the FMUs ask for the same evaluation twice in a row
//! (the last stage of a step and the first of the next, a sample and the outputs read after
//! it), and the second answer is the stored one.
//!
//! The key is every input of the function, compared bit for bit (so `-0.0` and `0.0`, or NaNs
//! of different payloads, are told apart as the computation would), parameters included: a hit returns exactly
//! the bits a new evaluation would give, so results never depend on the memo. It is not part
//! of a model's state (skipped when serialized, ignored by `==`).

use std::cell::RefCell;

/// The last key and value; see the module docs.
#[derive(Debug, Clone)]
pub struct Memo<const N: usize, V: Copy>(RefCell<Option<([u64; N], V)>>);

impl<const N: usize, V: Copy> Default for Memo<N, V> {
    fn default() -> Self {
        Memo(RefCell::new(None))
    }
}

/// Any two memos are equal: a model's value does not depend on what it has memoized.
impl<const N: usize, V: Copy> PartialEq for Memo<N, V> {
    fn eq(&self, _other: &Self) -> bool {
        true
    }
}

impl<const N: usize, V: Copy> Memo<N, V> {
    /// The value for `key`, computed by `f` unless it is the key of the last call. Errors are
    /// not memoized.
    pub fn get_or<E>(&self, key: &[f64; N], f: impl FnOnce() -> Result<V, E>) -> Result<V, E> {
        let bits = key.map(f64::to_bits);
        if let Some((k, v)) = &*self.0.borrow() {
            if *k == bits {
                return Ok(*v);
            }
        }
        let v = f()?;
        *self.0.borrow_mut() = Some((bits, v));
        Ok(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::Cell;

    #[test]
    fn hits_only_on_the_same_bits() {
        let memo: Memo<2, f64> = Memo::default();
        let calls = Cell::new(0);
        let f = |x: [f64; 2]| {
            calls.set(calls.get() + 1);
            Ok::<_, ()>(x[0] * x[1])
        };
        assert_eq!(memo.get_or(&[2.0, 3.0], || f([2.0, 3.0])), Ok(6.0));
        assert_eq!(memo.get_or(&[2.0, 3.0], || f([2.0, 3.0])), Ok(6.0));
        assert_eq!(calls.get(), 1);
        // -0.0 == 0.0, but not the same bits: computed again.
        assert_eq!(memo.get_or(&[-0.0, 3.0], || f([-0.0, 3.0])), Ok(-0.0));
        assert_eq!(memo.get_or(&[0.0, 3.0], || f([0.0, 3.0])), Ok(0.0));
        assert_eq!(calls.get(), 3);
        // NaN keys hit when the bits agree (the computation is deterministic).
        let nan = [f64::NAN, 1.0];
        assert!(memo.get_or(&nan, || f(nan)).unwrap().is_nan());
        assert!(memo.get_or(&nan, || f(nan)).unwrap().is_nan());
        assert_eq!(calls.get(), 4);
        // Errors are not stored.
        assert_eq!(memo.get_or(&[5.0, 5.0], || Err(())), Err(()));
        assert_eq!(memo.get_or(&[5.0, 5.0], || f([5.0, 5.0])), Ok(25.0));
        assert_eq!(calls.get(), 5);
        assert!(memo == Memo::default());
    }
}
