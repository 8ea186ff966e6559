//! Items grouped by bucket with a stable counting sort: a ray fan's directions by cube-face
//! cell, a light buffer's triangles by cell of direction, parallel rays' origins by cell of
//! their projection plane, the curtain walls' edges by sector of plan direction.
//!
//! One pass counts the items per bucket, a prefix sum gives each bucket's start, and a second
//! pass places the items, each bucket's start serving as its cursor and then put back, so the
//! builder holds only the starts and the items and refills them without allocating once they
//! have grown.

/// Items (`u32` indices) grouped by bucket, within a bucket in the order they were given.
#[derive(Clone, Debug, Default)]
pub struct Buckets {
    /// Per bucket, where its items start in `items`; one more at the end.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Buckets {
    /// Empty, with no buckets.
    pub fn new() -> Buckets {
        Buckets::default()
    }

    /// Regroups into `buckets` buckets the pairs `(item, bucket)` that `pairs()` yields (it is
    /// called twice and must yield the same pairs both times; `bucket < buckets`). An item may
    /// be in several buckets, or several times in one.
    pub fn fill<I: Iterator<Item = (u32, usize)>>(
        &mut self,
        buckets: usize,
        pairs: impl Fn() -> I,
    ) {
        self.start.clear();
        self.start.resize(buckets + 1, 0);
        for (_, b) in pairs() {
            self.start[b + 1] += 1;
        }
        for b in 0..buckets {
            self.start[b + 1] += self.start[b];
        }
        self.items.clear();
        self.items.resize(self.start[buckets] as usize, 0);
        // `start[b]` runs to the next bucket's start while placing, then is put back.
        for (item, b) in pairs() {
            let s = &mut self.start[b];
            self.items[*s as usize] = item;
            *s += 1;
        }
        for b in (1..=buckets).rev() {
            self.start[b] = self.start[b - 1];
        }
        self.start[0] = 0;
    }

    /// How many buckets there are.
    pub fn len(&self) -> usize {
        self.start.len().saturating_sub(1)
    }

    /// True when there are no buckets.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Where bucket `b`'s items start in [`Buckets::items`] (`b` up to the number of buckets,
    /// which gives the end).
    #[inline]
    pub fn start(&self, b: usize) -> usize {
        self.start[b] as usize
    }

    /// The items of bucket `b`.
    #[inline]
    pub fn get(&self, b: usize) -> &[u32] {
        self.run(b, b)
    }

    /// The items of the consecutive buckets `first..=last`, bucket by bucket.
    #[inline]
    pub fn run(&self, first: usize, last: usize) -> &[u32] {
        &self.items[self.start[first] as usize..self.start[last + 1] as usize]
    }

    /// Every item, bucket by bucket.
    pub fn items(&self) -> &[u32] {
        &self.items
    }

    /// The buckets in order, each its items.
    pub fn iter(&self) -> impl Iterator<Item = &[u32]> + '_ {
        self.start
            .windows(2)
            .map(|w| &self.items[w[0] as usize..w[1] as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernels::test_support::lcg;

    #[test]
    fn groups_as_a_stable_sort_by_bucket_does() {
        // The plain way: the pairs sorted by bucket with a stable sort keep their given order
        // within a bucket. Refilled with fewer and more buckets, and with none at all.
        let mut rnd = lcg(41);
        let mut b = Buckets::new();
        assert!(b.is_empty() && b.iter().count() == 0);
        for (buckets, count) in [(1, 0), (7, 50), (300, 40), (3, 1000), (64, 64), (0, 0)] {
            let pairs: Vec<(u32, usize)> = (0..count)
                .map(|_| ((rnd() * 20.0) as u32, (rnd() * buckets as f64) as usize))
                .collect();
            b.fill(buckets, || pairs.iter().copied());
            let mut sorted = pairs.clone();
            sorted.sort_by_key(|p| p.1);
            assert_eq!(b.len(), buckets);
            let items: Vec<u32> = sorted.iter().map(|p| p.0).collect();
            assert_eq!(b.items(), &items[..]);
            for k in 0..buckets {
                let want: Vec<u32> = sorted.iter().filter(|p| p.1 == k).map(|p| p.0).collect();
                assert_eq!(b.get(k), &want[..], "bucket {k} of {buckets}");
            }
            let listed: Vec<&[u32]> = b.iter().collect();
            assert_eq!(listed.len(), buckets);
            if buckets >= 3 {
                let want: Vec<u32> = sorted
                    .iter()
                    .filter(|p| (1..=2).contains(&p.1))
                    .map(|p| p.0)
                    .collect();
                assert_eq!(b.run(1, 2), &want[..]);
                assert_eq!(&b.items()[b.start(1)..b.start(3)], &want[..]);
            }
        }
    }
}
