//! Rainflow counting as ASTM E1049-85 §5.4.4: the record reduced to its turning points, the
//! three-point rule on a stack, ranges that contain the starting point counted as half cycles
//! and the residual counted as half cycles.

/// One counted range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// Peak-to-valley range (the record's units).
    pub range: f64,
    /// Mean of the two extremes.
    pub mean: f64,
    /// 1 for a full cycle, 0.5 for a half cycle.
    pub count: f64,
}

/// The peaks and valleys of `series`, its first and last points kept; plateaus count once and
/// non-finite values are skipped.
pub fn turning_points(series: &[f64]) -> Vec<f64> {
    let mut points: Vec<f64> = Vec::new();
    for &y in series.iter().filter(|y| y.is_finite()) {
        match points.len() {
            0 => points.push(y),
            1 => {
                if y != points[0] {
                    points.push(y);
                }
            }
            n => {
                let (a, b) = (points[n - 2], points[n - 1]);
                if y == b {
                    continue;
                }
                // Still rising or still falling: the last point is not a turning point.
                if (b - a) * (y - b) > 0.0 {
                    points[n - 1] = y;
                } else {
                    points.push(y);
                }
            }
        }
    }
    points
}

/// The three-point rule on a stack of turning points, its top two in `a`, `b` (of `live`, at
/// most 2 counted there) and the rest in `deep`: a half cycle from the start is taken when
/// `deep` is empty, so no point ever shifts.
struct Counter {
    deep: Vec<f64>,
    a: f64,
    b: f64,
    live: u8,
    cycles: Vec<Cycle>,
}

#[inline]
fn cycle(a: f64, b: f64, count: f64) -> Cycle {
    Cycle {
        range: (a - b).abs(),
        mean: 0.5 * (a + b),
        count,
    }
}

impl Counter {
    /// Pushes a turning point, first taking off the ranges it closes (the stack rule with the
    /// new point compared before it is stored).
    #[inline(always)]
    fn push(&mut self, point: f64) {
        match self.live {
            0 => {
                self.b = point;
                self.live = 1;
                return;
            }
            1 => {
                self.a = self.b;
                self.b = point;
                self.live = 2;
                return;
            }
            _ => {}
        }
        loop {
            let (a, b) = (self.a, self.b);
            if (point - b).abs() < (b - a).abs() {
                self.deep.push(a);
                self.a = b;
                self.b = point;
                return;
            }
            match self.deep.pop() {
                None => {
                    // Y contains the starting point: half a cycle, the start moves on.
                    self.cycles.push(cycle(a, b, 0.5));
                    self.a = b;
                    self.b = point;
                    return;
                }
                Some(below) => {
                    self.cycles.push(cycle(a, b, 1.0));
                    match self.deep.pop() {
                        None => {
                            self.a = below;
                            self.b = point;
                            return;
                        }
                        Some(lower) => {
                            self.a = lower;
                            self.b = below;
                        }
                    }
                }
            }
        }
    }
}

/// The cycles of `series` in the order the standard extracts them: turning points found on the
/// fly (as [`turning_points`]) and fed to the stack rule, the residual counted as half cycles.
pub fn count(series: &[f64]) -> Vec<Cycle> {
    let mut counter = Counter {
        deep: Vec::with_capacity(256),
        a: 0.0,
        b: 0.0,
        live: 0,
        cycles: Vec::with_capacity(series.len() / 3 + 16),
    };
    let mut points = series.iter().copied().filter(|y| y.is_finite());
    let Some(first) = points.next() else {
        return counter.cycles;
    };
    counter.push(first);
    // Turning points are gathered without branches in a small buffer: `buf[..k]` confirmed,
    // `buf[k]` the candidate after them, `direction` the sign of the move to it (0 before any
    // move); a move the other way confirms the candidate. Full buffers go to the stack rule.
    const CHUNK: usize = 4096;
    let mut buf = [0.0f64; CHUNK + 1];
    let mut k = 0usize;
    buf[0] = first;
    let mut candidate = first;
    let mut direction = 0.0f64;
    for y in points {
        let d = y - candidate;
        k += usize::from(d * direction < 0.0);
        buf[k] = y;
        direction = if d == 0.0 { direction } else { d.signum() };
        candidate = y;
        if k == CHUNK {
            for p in &buf[..CHUNK] {
                counter.push(*p);
            }
            buf[0] = buf[CHUNK];
            k = 0;
        }
    }
    if direction != 0.0 {
        for p in &buf[..=k] {
            counter.push(*p);
        }
    }
    let Counter {
        mut deep,
        a,
        b,
        live,
        mut cycles,
    } = counter;
    match live {
        2 => deep.extend([a, b]),
        1 => deep.push(b),
        _ => {}
    }
    for pair in deep.windows(2) {
        cycles.push(cycle(pair[0], pair[1], 0.5));
    }
    cycles
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turning_points_drop_monotone_runs_and_plateaus() {
        assert_eq!(
            turning_points(&[0.0, 1.0, 2.0, 2.0, 1.0, 1.0, 3.0, f64::NAN, 0.0]),
            vec![0.0, 2.0, 1.0, 3.0, 0.0]
        );
        assert_eq!(turning_points(&[1.0, 1.0, 1.0]), vec![1.0]);
        assert!(count(&[1.0, 1.0]).is_empty());
    }

    /// The textbook form: turning points first, then the stack rule with shifts.
    fn reference(series: &[f64]) -> Vec<Cycle> {
        let mut cycles = Vec::new();
        let mut stack: Vec<f64> = Vec::new();
        for point in turning_points(series) {
            stack.push(point);
            while stack.len() >= 3 {
                let n = stack.len();
                let x = (stack[n - 1] - stack[n - 2]).abs();
                let y = (stack[n - 2] - stack[n - 3]).abs();
                if x < y {
                    break;
                }
                if n == 3 {
                    cycles.push(cycle(stack[0], stack[1], 0.5));
                    stack.remove(0);
                } else {
                    cycles.push(cycle(stack[n - 3], stack[n - 2], 1.0));
                    let last = stack[n - 1];
                    stack.truncate(n - 3);
                    stack.push(last);
                }
            }
        }
        for pair in stack.windows(2) {
            cycles.push(cycle(pair[0], pair[1], 0.5));
        }
        cycles
    }

    #[test]
    fn the_streaming_count_is_the_textbook_count() {
        // A drifting random walk with plateaus and a NaN: the residual is long and the start
        // moves often.
        let mut state = 12345u64;
        let mut y = 0.0;
        let series: Vec<f64> = (0..20_000)
            .map(|i| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (state >> 11) as f64 / (1u64 << 53) as f64;
                if i % 97 != 0 {
                    y += (u - 0.48) * 3.0;
                }
                if i == 5000 {
                    f64::NAN
                } else {
                    (y * 8.0).round() / 8.0
                }
            })
            .collect();
        let a = count(&series);
        let b = reference(&series);
        assert!(a.len() > 4000, "{} cycles", a.len());
        assert_eq!(a, b);
    }
}
