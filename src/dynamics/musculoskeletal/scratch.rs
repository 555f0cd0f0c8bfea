//! Per-thread, per-scalar-type workspaces for `&self` dynamics evaluated with many scalar
//! types (f64, duals, hyper-duals): allocated on first use, reused afterwards.

use std::any::{Any, TypeId};
use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};

/// One workspace: owner id, its type, the boxed workspace.
type Slot = (u64, TypeId, Box<dyn Any>);

thread_local! {
    static SLOTS: RefCell<Vec<Slot>> = const { RefCell::new(Vec::new()) };
}

static NEXT_ID: AtomicU64 = AtomicU64::new(1);

/// A fresh owner id (one per dynamics object, so two models never share a workspace).
pub fn new_owner() -> u64 {
    NEXT_ID.fetch_add(1, Ordering::Relaxed)
}

/// Run `f` on this thread's workspace of type `W` for `owner`, creating it with `make` the
/// first time. Re-entrant: a nested call for the same owner and type gets its own workspace.
pub fn with<W: Any, R>(owner: u64, make: impl FnOnce() -> W, f: impl FnOnce(&mut W) -> R) -> R {
    let key = TypeId::of::<W>();
    let taken = SLOTS.with(|s| {
        let mut s = s.borrow_mut();
        let k = s.iter().position(|(o, t, _)| *o == owner && *t == key)?;
        Some(s.swap_remove(k).2)
    });
    let mut boxed: Box<dyn Any> = taken.unwrap_or_else(|| Box::new(make()));
    let w = boxed.downcast_mut::<W>().expect("workspace type");
    let r = f(w);
    SLOTS.with(|s| s.borrow_mut().push((owner, key, boxed)));
    r
}

/// Drop this thread's workspaces of `owner`.
pub fn release(owner: u64) {
    let _ = SLOTS.try_with(|s| {
        if let Ok(mut s) = s.try_borrow_mut() {
            s.retain(|(o, _, _)| *o != owner);
        }
    });
}
