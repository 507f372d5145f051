//! A one-entry memo of a pure function: the FMUs ask for the same evaluation twice in a row
//! (the last stage of a step and the first of the next, a sample and the outputs read after
//! it), and the second answer is the stored one.
//!
//! The key is every input of the function, compared bit for bit (so `-0.0` and `0.0`, or NaNs
//! of different payloads, are told apart as the computation would), parameters included: a hit returns exactly
//! the bits a new evaluation would give, so results never depend on the memo. It is not part
//! of a model's state (skipped when serialized, ignored by `==`).

use std::cell::RefCell;

/// The last key (`None` before the first value or after a failed one) and value; see the
/// module docs.
#[derive(Debug, Clone)]
pub struct Memo<const N: usize, V: Copy>(RefCell<(Option<[u64; N]>, V)>);

impl<const N: usize, V: Copy + Default> Default for Memo<N, V> {
    fn default() -> Self {
        Memo(RefCell::new((None, V::default())))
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
        self.read_or_fill(
            key,
            |v| {
                *v = f()?;
                Ok(())
            },
            |v| *v,
        )
    }

    /// `read` of the value for `key`, which `fill` writes in place unless `key` is the key of
    /// the last call: a large value is neither moved in nor copied out. A failed `fill` leaves
    /// no value.
    #[inline]
    pub fn read_or_fill<E, R>(
        &self,
        key: &[f64; N],
        fill: impl FnOnce(&mut V) -> Result<(), E>,
        read: impl FnOnce(&V) -> R,
    ) -> Result<R, E> {
        let bits = key.map(f64::to_bits);
        let mut slot = self.0.borrow_mut();
        let (k, v) = &mut *slot;
        if *k != Some(bits) {
            *k = None;
            fill(v)?;
            *k = Some(bits);
        }
        Ok(read(v))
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

    #[test]
    fn fills_in_place_and_forgets_a_failed_fill() {
        let memo: Memo<1, [f64; 3]> = Memo::default();
        let fills = Cell::new(0);
        let fill = |v: &mut [f64; 3], x: f64| {
            fills.set(fills.get() + 1);
            *v = [x, 2.0 * x, 3.0 * x];
            if x < 0.0 { Err(()) } else { Ok(()) }
        };
        let sum = |v: &[f64; 3]| v.iter().sum::<f64>();
        assert_eq!(memo.read_or_fill(&[1.0], |v| fill(v, 1.0), sum), Ok(6.0));
        assert_eq!(
            memo.read_or_fill(&[1.0], |v| fill(v, 1.0), |v| v[2]),
            Ok(3.0)
        );
        assert_eq!(fills.get(), 1);
        // A failed fill wrote the slot but leaves no key: the same key is filled again, and
        // the old key no longer hits either.
        assert_eq!(memo.read_or_fill(&[-1.0], |v| fill(v, -1.0), sum), Err(()));
        assert_eq!(memo.read_or_fill(&[-1.0], |v| fill(v, -1.0), sum), Err(()));
        assert_eq!(memo.read_or_fill(&[1.0], |v| fill(v, 1.0), sum), Ok(6.0));
        assert_eq!(fills.get(), 4);
        // get_or and read_or_fill share the slot.
        assert_eq!(memo.get_or(&[1.0], || Err(())), Ok([1.0, 2.0, 3.0]));
        assert_eq!(fills.get(), 4);
    }
}
