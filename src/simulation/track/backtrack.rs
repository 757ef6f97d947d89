//! Where every sample of a window falls, the fault is often a step or two earlier (a foot
//! put down where no later correction can hold it): the search goes back, each try
//! further, and never ends sooner than where it first got stuck. The bookkeeping lives
//! apart from the search so that it can be tested without a robot.

use super::Node;

/// Where the search goes back to when a window leaves no sample standing: the furthest
/// place it got stuck, how often it went back for it, and where the next try starts.
pub(super) struct Backtrack {
    limit: usize,
    /// The furthest window start where every sample fell, and the states kept there: if
    /// no try gets past it, the search ends there, never sooner than it first did.
    pub(super) furthest: Option<(usize, Vec<Node>)>,
    tries: usize,
    /// Times gone back over the whole search (it also varies the draws of each try).
    pub(super) count: usize,
}

impl Backtrack {
    pub(super) fn new(limit: usize) -> Backtrack {
        Backtrack {
            limit,
            furthest: None,
            tries: 0,
            count: 0,
        }
    }

    /// A try is under way: sample wider and more until the search is past where it got
    /// stuck.
    pub(super) fn retrying(&self, a: usize) -> bool {
        self.tries > 0 && self.furthest.as_ref().is_some_and(|(f, _)| a <= *f)
    }

    /// The window starting at `a` left nothing standing (`kept`: the states at its start;
    /// `earlier`: how many window starts before it are kept). Returns how many of those
    /// to go back past before the state to restart from (the last `k` are dropped, the
    /// one before them is the restart), or `None`: give up.
    pub(super) fn stuck(&mut self, a: usize, kept: Vec<Node>, earlier: usize) -> Option<usize> {
        if self.furthest.as_ref().is_none_or(|(f, _)| a > *f) {
            self.furthest = Some((a, kept));
            self.tries = 0;
        }
        if self.tries >= self.limit || earlier == 0 {
            return None;
        }
        self.tries += 1;
        self.count += 1;
        // Each try starts one window further back: the first two windows before.
        let go = (self.tries + 1).min(earlier);
        Some(go - 1)
    }

    /// The search got to `a`: past where it was stuck, the next stuck place starts afresh.
    pub(super) fn advanced(&mut self, a: usize) {
        if self.furthest.as_ref().is_some_and(|(f, _)| a > *f) {
            self.furthest = None;
            self.tries = 0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stuck_search_goes_further_back_each_try_and_ends_where_it_got_furthest() {
        let mut b = Backtrack::new(3);
        // Stuck at frame 50 with 5 window starts kept before it: back two, then three...
        assert_eq!(b.stuck(50, Vec::new(), 5), Some(1));
        assert!(b.retrying(40) && b.retrying(50) && !b.retrying(51));
        // ...stuck again sooner (at 40): the furthest place stays 50, one window further back.
        assert_eq!(b.stuck(40, Vec::new(), 3), Some(2));
        assert_eq!(b.stuck(50, Vec::new(), 5), Some(3));
        assert_eq!(
            b.stuck(50, Vec::new(), 5),
            None,
            "three tries, then it gives up"
        );
        assert_eq!(b.furthest.as_ref().map(|f| f.0), Some(50));
        assert_eq!(b.count, 3);
        // Past it, the next stuck place gets its own tries; never further back than kept.
        let mut b = Backtrack::new(3);
        b.stuck(50, Vec::new(), 5);
        b.advanced(60);
        assert!(b.furthest.is_none() && !b.retrying(55));
        assert_eq!(
            b.stuck(70, Vec::new(), 1),
            Some(0),
            "only the window before is kept"
        );
        assert_eq!(
            b.stuck(70, Vec::new(), 0),
            None,
            "nothing kept before: give up"
        );
        assert_eq!(Backtrack::new(0).stuck(10, Vec::new(), 5), None);
    }
}
