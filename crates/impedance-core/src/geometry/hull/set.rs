//! qhull 2020.2's sets (`qset_r.c`, `setT`) with their element orders, for the port of qhull's facet merging:
//! a merged facet's vertices, neighbours and ridges are qhull sets, and which vertex, neighbour or ridge qhull
//! visits first — and so which facets it merges, which vertex it renames and how `qh_triangulate` splits a
//! facet — follows from how each set operation reorders its elements:
//!
//! - `qh_setappend` appends; `qh_setdel` / `qh_setdelnth` (unsorted sets) move the *last* element into the
//!   hole; `qh_setdelsorted` / `qh_setdelnthsorted` shift the tail down one; `qh_setaddnth` shifts it up one;
//! - an element may be set to NULL (`SETelem_(set, i) = NULL`, `qh_setreplace(.., NULL)`, `qh_setzero`): the
//!   set keeps its size, but `FOREACH` iteration ([`QSet::iter`]) stops at the first NULL, as do the searches
//!   of `qh_setdel`, `qh_setdelsorted`, `qh_setreplace` and `qh_setin`; `qh_setcompact` removes the NULLs;
//! - a NULL set and an empty set behave alike (qhull frees empty sets; [`QSet::default`] is both).
//!
//! Memory (`qh_setlarger`, `qh_setfree`, temporary sets) is Rust's. Where qhull would stop with an internal
//! error (an index out of bounds, `qh_setreplace` of a missing element) these return an `Err`.

/// A qhull `setT` of `T` (a facet, vertex or ridge id): `e[i]` is `None` where qhull's slot holds NULL.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct QSet<T> {
    e: Vec<Option<T>>,
}

impl<T> Default for QSet<T> {
    fn default() -> Self {
        QSet { e: Vec::new() }
    }
}

/// An index outside a set, or an element missing from it (qhull's internal errors QH6171–QH6182).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SetError(pub(crate) &'static str);

impl<T: Copy + PartialEq> QSet<T> {
    /// `qh_setnew` (with its elements): a set holding `elems` in order.
    pub(crate) fn from_slice(elems: &[T]) -> Self {
        QSet {
            e: elems.iter().map(|&x| Some(x)).collect(),
        }
    }

    /// `qh_setsize`: the number of slots in use, NULL slots included.
    pub(crate) fn size(&self) -> usize {
        self.e.len()
    }

    /// `FOREACHelem_`: the elements up to the first NULL.
    pub(crate) fn iter(&self) -> impl Iterator<Item = T> + '_ {
        self.e.iter().map_while(|&x| x)
    }

    /// The elements up to the first NULL, copied (for loops that change the set while visiting it the way
    /// qhull's do not; qhull's own such loops are ported with indices).
    pub(crate) fn to_vec(&self) -> Vec<T> {
        self.iter().collect()
    }

    /// `SETelem_(set, n)` (`SETfirst_`, `SETsecond_`): slot `n`, `None` for a NULL slot or past the end.
    pub(crate) fn nth(&self, n: usize) -> Option<T> {
        self.e.get(n).copied().flatten()
    }

    /// `SETelem_(set, n) = elem` (NULL where `elem` is `None`).
    pub(crate) fn set_nth(&mut self, n: usize, elem: Option<T>) -> Result<(), SetError> {
        let slot = self.e.get_mut(n).ok_or(SetError("qh_setelem: index out of bounds"))?;
        *slot = elem;
        Ok(())
    }

    /// `SETfirst_`.
    pub(crate) fn first(&self) -> Option<T> {
        self.nth(0)
    }

    /// `SETsecond_`.
    pub(crate) fn second(&self) -> Option<T> {
        self.nth(1)
    }

    /// `SETempty_` (true for a set whose first slot is NULL, as qhull's macro tests).
    pub(crate) fn is_empty(&self) -> bool {
        self.first().is_none()
    }

    /// `qh_setappend`: `elem` becomes the last element.
    pub(crate) fn append(&mut self, elem: T) {
        self.e.push(Some(elem));
    }

    /// `qh_setappend_set`: `other`'s slots (NULLs included) after this set's.
    pub(crate) fn append_set(&mut self, other: &QSet<T>) {
        self.e.extend_from_slice(&other.e);
    }

    /// `qh_setappend2ndlast`: `elem` goes before the last element (the set must not be empty).
    pub(crate) fn append2ndlast(&mut self, elem: T) -> Result<(), SetError> {
        let last = self.e.pop().ok_or(SetError("qh_setappend2ndlast: empty set"))?;
        self.e.push(Some(elem));
        self.e.push(last);
        Ok(())
    }

    /// `qh_setaddnth`: `elem` becomes element `nth`, the tail moves up one (`nth` ≤ size).
    pub(crate) fn addnth(&mut self, nth: usize, elem: T) -> Result<(), SetError> {
        if nth > self.e.len() {
            return Err(SetError("qh_setaddnth: nth is out of bounds"));
        }
        self.e.insert(nth, Some(elem));
        Ok(())
    }

    /// `qh_setunique`: appends `elem` unless `qh_setin`; true if appended.
    pub(crate) fn unique(&mut self, elem: T) -> bool {
        if self.contains(elem) {
            return false;
        }
        self.append(elem);
        true
    }

    /// `qh_setin`: whether `elem` is before the first NULL.
    pub(crate) fn contains(&self, elem: T) -> bool {
        self.iter().any(|x| x == elem)
    }

    /// `qh_setindex`: the first slot holding `elem`, NULL slots skipped over (not a stop).
    pub(crate) fn index(&self, elem: T) -> Option<usize> {
        self.e.iter().position(|&x| x == Some(elem))
    }

    /// `qh_setlast`: the last slot (`None` if it is NULL or the set is empty).
    pub(crate) fn last(&self) -> Option<T> {
        self.e.last().copied().flatten()
    }

    /// The first slot holding `elem` before the first NULL (the search of `qh_setdel`, `qh_setreplace`).
    fn find(&self, elem: T) -> Option<usize> {
        self.e.iter().map_while(|&x| x).position(|x| x == elem)
    }

    /// `qh_setdel` (unsorted): deletes the first `elem` before a NULL, moving the last slot into its place;
    /// true if found.
    pub(crate) fn del(&mut self, elem: T) -> bool {
        match self.find(elem) {
            Some(i) => {
                self.e.swap_remove(i);
                true
            }
            None => false,
        }
    }

    /// `qh_setdelnth` (unsorted): deletes slot `nth`, moving the last slot into its place.
    pub(crate) fn delnth(&mut self, nth: usize) -> Result<Option<T>, SetError> {
        if nth >= self.e.len() {
            return Err(SetError("qh_setdelnth: nth is out of bounds"));
        }
        Ok(self.e.swap_remove(nth))
    }

    /// `qh_setdellast`: removes and returns the last slot (`None` for an empty set or one whose first slot
    /// is NULL, as qhull's test of `e[0]`).
    pub(crate) fn dellast(&mut self) -> Option<T> {
        if self.is_empty() {
            return None;
        }
        self.e.pop().flatten()
    }

    /// `qh_setdelsorted`: deletes the first `elem` before a NULL, shifting the rest down one; true if
    /// found. (qhull's shift stops after the first NULL behind it; the sets it deletes from sorted have none.)
    pub(crate) fn delsorted(&mut self, elem: T) -> bool {
        match self.find(elem) {
            Some(i) => {
                self.e.remove(i);
                true
            }
            None => false,
        }
    }

    /// `qh_setdelnthsorted`: deletes slot `nth`, shifting the rest down one.
    pub(crate) fn delnthsorted(&mut self, nth: usize) -> Result<Option<T>, SetError> {
        if nth >= self.e.len() {
            return Err(SetError("qh_setdelnthsorted: nth is out of bounds"));
        }
        Ok(self.e.remove(nth))
    }

    /// `qh_setnew_delnthsorted`: a new set of this set's first `size` slots without slot `nth`, after
    /// `prepend` NULL slots (qhull leaves them undefined for the caller to fill).
    pub(crate) fn new_delnthsorted(&self, size: usize, nth: usize, prepend: usize) -> Result<Self, SetError> {
        if nth >= size || size > self.e.len() {
            return Err(SetError("qh_setnew_delnthsorted: nth is out of bounds"));
        }
        let mut e = Vec::with_capacity(size - 1 + prepend);
        e.resize(prepend, None);
        e.extend_from_slice(&self.e[..nth]);
        e.extend_from_slice(&self.e[nth + 1..size]);
        Ok(QSet { e })
    }

    /// `qh_setreplace`: the first `old` before a NULL becomes `new` (NULL where `None`).
    pub(crate) fn replace(&mut self, old: T, new: Option<T>) -> Result<(), SetError> {
        let i = self
            .find(old)
            .ok_or(SetError("qh_setreplace: element not found in set"))?;
        self.e[i] = new;
        Ok(())
    }

    /// `qh_settruncate`: keeps the first `size` slots.
    pub(crate) fn truncate(&mut self, size: usize) -> Result<(), SetError> {
        if size > self.e.len() {
            return Err(SetError("qh_settruncate: size out of bounds"));
        }
        self.e.truncate(size);
        Ok(())
    }

    /// `qh_setzero`: the set gets `size` slots, those from `idx` on NULL (qhull requires `idx < size` ≤ the
    /// set's capacity; here slots past the current size are added as NULLs).
    pub(crate) fn zero(&mut self, idx: usize, size: usize) -> Result<(), SetError> {
        if idx >= size {
            return Err(SetError("qh_setzero: index or size out of bounds"));
        }
        self.e.resize(size, None);
        for slot in &mut self.e[idx..] {
            *slot = None;
        }
        Ok(())
    }

    /// `qh_setcompact`: removes the NULL slots, keeping the order of the others.
    pub(crate) fn compact(&mut self) {
        self.e.retain(Option::is_some);
    }

    /// `qh_setequal` (sorted sets): the same slots in the same order.
    pub(crate) fn equal(&self, other: &QSet<T>) -> bool {
        self.e == other.e
    }

    /// `qh_setequal_skip`: equal once slot `skip_a` of this set and slot `skip_b` of `other` are left out
    /// (compared up to this set's first NULL, as qhull's loop).
    pub(crate) fn equal_skip(&self, skip_a: usize, other: &QSet<T>, skip_b: usize) -> bool {
        let a = self.e.iter().enumerate().filter(|&(i, _)| i != skip_a).map(|(_, &x)| x);
        let mut b = other
            .e
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != skip_b)
            .map(|(_, &x)| x);
        for x in a {
            let Some(x) = x else { break };
            if b.next() != Some(Some(x)) {
                return false;
            }
        }
        matches!(b.next(), None | Some(None))
    }

    /// `qh_setequal_except`: sorted sets equal except for `skip_a` in this set and `skip_b` in `other` (with
    /// `skip_b` `None`, any one element of `other`); false if either skipped element is missing.
    pub(crate) fn equal_except(&self, skip_a: T, other: &QSet<T>, skip_b: Option<T>) -> bool {
        let a = |i: usize| self.e.get(i).copied().flatten();
        let b = |i: usize| other.e.get(i).copied().flatten();
        let (mut i, mut j, mut skip, mut skip_b) = (0, 0, 0, skip_b);
        // qhull's loop advances one slot of each set per turn; both sets end by the turn after the longer
        let bound = self.e.len() + other.e.len() + 2;
        for _ in 0..bound {
            if a(i) == Some(skip_a) {
                skip += 1;
                i += 1;
            }
            match skip_b {
                Some(sb) => {
                    if b(j) == Some(sb) {
                        skip += 1;
                        j += 1;
                    }
                }
                None => {
                    if a(i) != b(j) {
                        skip += 1;
                        skip_b = b(j);
                        j += 1;
                        if skip_b.is_none() {
                            return false;
                        }
                    }
                }
            }
            if a(i).is_none() {
                return skip == 2 && b(j).is_none();
            }
            if a(i) != b(j) {
                return false;
            }
            i += 1;
            j += 1;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(x: &[u32]) -> QSet<u32> {
        QSet::from_slice(x)
    }

    #[test]
    fn unsorted_deletes_move_the_last_element_into_the_hole() {
        let mut a = s(&[1, 2, 3, 4, 5]);
        assert!(a.del(2));
        assert_eq!(a.to_vec(), [1, 5, 3, 4]);
        assert!(!a.del(9));
        assert_eq!(a.delnth(0), Ok(Some(1)));
        assert_eq!(a.to_vec(), [4, 5, 3]);
        assert!(a.del(3));
        assert_eq!(a.to_vec(), [4, 5]);
        assert_eq!(a.dellast(), Some(5));
        assert!(a.delnth(1).is_err());
    }

    #[test]
    fn sorted_deletes_and_inserts_shift() {
        let mut a = s(&[9, 7, 5, 3]);
        assert!(a.delsorted(7));
        assert_eq!(a.to_vec(), [9, 5, 3]);
        assert_eq!(a.addnth(1, 6), Ok(()));
        assert_eq!(a.to_vec(), [9, 6, 5, 3]);
        assert_eq!(a.addnth(4, 1), Ok(()));
        assert!(a.addnth(6, 0).is_err());
        assert_eq!(a.delnthsorted(0), Ok(Some(9)));
        assert_eq!(a.to_vec(), [6, 5, 3, 1]);
        assert_eq!(
            a.new_delnthsorted(4, 2, 1).map(|n| n.e),
            Ok(vec![None, Some(6), Some(5), Some(1)])
        );
        a.append2ndlast(2).unwrap();
        assert_eq!(a.to_vec(), [6, 5, 3, 2, 1]);
    }

    #[test]
    fn a_null_slot_stops_iteration_and_searches_but_keeps_the_size() {
        let mut a = s(&[1, 2, 3, 4]);
        a.replace(2, None).unwrap();
        assert_eq!(a.size(), 4);
        assert_eq!(a.to_vec(), [1]);
        assert!(!a.contains(3));
        assert_eq!(a.index(3), Some(2));
        assert!(!a.del(3));
        assert!(a.replace(4, Some(5)).is_err());
        a.set_nth(3, Some(6)).unwrap();
        assert_eq!(a.last(), Some(6));
        a.compact();
        assert_eq!(a.to_vec(), [1, 3, 6]);
        a.zero(1, 4).unwrap();
        assert_eq!(a.size(), 4);
        assert_eq!(a.to_vec(), [1]);
        a.truncate(1).unwrap();
        assert!(a.unique(7));
        assert!(!a.unique(1));
        assert_eq!(a.to_vec(), [1, 7]);
    }

    #[test]
    fn set_comparisons() {
        let (a, b) = (s(&[9, 7, 5]), s(&[9, 6, 5]));
        assert!(a.equal(&s(&[9, 7, 5])) && !a.equal(&b));
        assert!(a.equal_skip(1, &b, 1));
        assert!(!a.equal_skip(0, &b, 0));
        assert!(a.equal_except(7, &b, Some(6)));
        assert!(a.equal_except(7, &b, None));
        assert!(!a.equal_except(9, &b, None));
        assert!(!a.equal_except(7, &s(&[9, 6, 5, 4]), Some(6)));
        assert!(s(&[5, 3]).equal_except(5, &s(&[4, 3]), None));
    }
}
