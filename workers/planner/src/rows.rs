//! Compressed rows: lists of `u32` by index in one buffer (an operator's preconditions, an
//! atom's adders, a fact's consumers). Planning builds these before every search, where a
//! `Vec` per row costs an allocation each, and its hot loops read them contiguously.

/// Rows of `u32` items: row `i` is `items[start[i]..start[i + 1]]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Rows {
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Default for Rows {
    fn default() -> Self {
        Self::new()
    }
}

impl Rows {
    /// No rows yet; fill with [`Rows::push`] / [`Rows::extend`], then [`Rows::close`] each row.
    pub(crate) fn new() -> Self {
        Self {
            start: vec![0],
            items: Vec::new(),
        }
    }

    /// Appends an item to the open row.
    #[inline]
    pub(crate) fn push(&mut self, item: u32) {
        self.items.push(item);
    }

    /// Appends items to the open row.
    #[inline]
    pub(crate) fn extend(&mut self, items: impl IntoIterator<Item = u32>) {
        self.items.extend(items);
    }

    /// Ends the open row.
    #[inline]
    pub(crate) fn close(&mut self) {
        self.start.push(self.items.len() as u32);
    }

    /// Number of items in all rows, the open one included.
    pub(crate) fn items_len(&self) -> usize {
        self.items.len()
    }

    /// Number of closed rows.
    pub(crate) fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// Row `i`.
    #[inline]
    pub(crate) fn get(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Rows `0..n` from (row, item) pairs; items keep their order within a row.
    pub(crate) fn from_pairs(n: usize, pairs: impl Iterator<Item = (u32, u32)> + Clone) -> Self {
        let mut start = vec![0u32; n + 1];
        for (r, _) in pairs.clone() {
            start[r as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[n] as usize];
        for (r, item) in pairs {
            items[fill[r as usize] as usize] = item;
            fill[r as usize] += 1;
        }
        Self { start, items }
    }

    /// The transpose over `n` targets: row `t` lists the rows containing `t`, ascending.
    pub(crate) fn transpose(&self, n: usize) -> Rows {
        Rows::from_pairs(
            n,
            (0..self.len()).flat_map(|r| self.get(r).iter().map(move |&t| (t, r as u32))),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::Rows;

    #[test]
    fn rows_transpose_and_pairs_keep_order() {
        let mut r = Rows::new();
        r.extend([2, 0]);
        r.close();
        r.close();
        r.push(2);
        r.close();
        assert_eq!(r.len(), 3);
        assert_eq!(r.get(0), &[2, 0]);
        assert!(r.get(1).is_empty());
        let t = r.transpose(3);
        assert_eq!(t.len(), 3);
        assert_eq!(t.get(0), &[0]);
        assert!(t.get(1).is_empty());
        assert_eq!(t.get(2), &[0, 2]);
        let p = Rows::from_pairs(2, [(1, 7), (0, 5), (1, 3)].into_iter());
        assert_eq!(p.get(0), &[5]);
        assert_eq!(p.get(1), &[7, 3]);
    }
}
