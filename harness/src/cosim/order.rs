//! The order in which connections are evaluated at a communication point, so that an output
//! with direct feed-through is read only after the inputs it depends on were set; a cycle is an
//! algebraic loop.

/// One connection as the ordering sees it.
#[derive(Debug, Clone)]
pub struct Link {
    /// Instance and variable index of the source output.
    pub from: (usize, usize),
    /// Instance and variable index of the destination input.
    pub to: (usize, usize),
}

/// Topological order of `links`. `feeds_through(instance, output, input)` tells whether that
/// output depends directly on that input. Err: the links on a cycle.
pub fn evaluation_order(
    links: &[Link],
    feeds_through: impl Fn(usize, usize, usize) -> bool,
) -> Result<Vec<usize>, Vec<usize>> {
    let n = links.len();
    // before[j]: links that must be evaluated before link j.
    let mut indegree = vec![0usize; n];
    let mut after: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, a) in links.iter().enumerate() {
        for (j, b) in links.iter().enumerate() {
            // a sets an input of b's source instance that b's output depends on.
            if a.to.0 == b.from.0 && feeds_through(b.from.0, b.from.1, a.to.1) {
                after[i].push(j);
                indegree[j] += 1;
            }
        }
    }
    let mut ready: Vec<usize> = (0..n).filter(|&j| indegree[j] == 0).rev().collect();
    let mut order = Vec::with_capacity(n);
    while let Some(i) = ready.pop() {
        order.push(i);
        for &j in after[i].iter().rev() {
            indegree[j] -= 1;
            if indegree[j] == 0 {
                ready.push(j);
            }
        }
    }
    if order.len() == n {
        Ok(order)
    } else {
        Err((0..n).filter(|&j| indegree[j] > 0).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn link(from: (usize, usize), to: (usize, usize)) -> Link {
        Link { from, to }
    }

    #[test]
    fn feed_through_chains_are_evaluated_upstream_first() {
        // Variables: 0 = input u, 1 = output y (y depends on u) in every instance.
        // Given downstream first: b.y -> c.u, then a.y -> b.u.
        let links = [link((1, 1), (2, 0)), link((0, 1), (1, 0))];
        let order = evaluation_order(&links, |_, out, inp| out == 1 && inp == 0).unwrap();
        assert_eq!(order, [1, 0]);
    }

    #[test]
    fn without_feed_through_the_given_order_is_kept() {
        let links = [link((1, 1), (0, 0)), link((0, 1), (1, 0))];
        assert_eq!(evaluation_order(&links, |_, _, _| false).unwrap(), [0, 1]);
    }

    #[test]
    fn a_cycle_through_feed_through_is_an_algebraic_loop() {
        let links = [
            link((0, 1), (1, 0)),
            link((1, 1), (0, 0)),
            link((2, 1), (3, 0)),
        ];
        let cycle = evaluation_order(&links, |i, _, _| i < 2).unwrap_err();
        assert_eq!(cycle, [0, 1]);
    }
}
