//! Fill-reducing orderings for the sparse Cholesky factor of FE stiffness matrices.
//!
//! On 3D solid meshes a nested-dissection ordering fills the factor less than a
//! minimum-degree one: a separator of `O(n^(2/3))` DOFs splits the mesh, each half is
//! ordered recursively, and the separator comes last, so the dense fronts are those of
//! the separators (George 1973; for 3D grids `nnz(L) = O(n^(4/3))` against the larger
//! growth minimum degree shows on them). The multilevel partitioner is METIS 5
//! (`METIS_NodeND`; Karypis & Kumar 1998), built from its vendored C source by the
//! `metis-sys` crate: no system library is needed. METIS compresses vertices with
//! identical adjacency (the three DOFs of a node) itself.
//!
//! [`Ordering::Auto`] takes nested dissection from [`ND_MIN_DOFS`] DOFs up and faer's
//! approximate minimum degree below, where the two fill about alike and AMD is
//! cheaper to compute. `GEARFLEX_ORDERING=amd|metis` overrides the choice, and
//! `GEARFLEX_TIMING=1` prints the ordering, symbolic and numeric times and `nnz(L)` of
//! every factorisation to stderr.

use crate::error::{Error, Result};
use faer::sparse::SymbolicSparseColMatRef;

/// From this many unknowns up, [`Ordering::Auto`] orders by nested dissection.
pub const ND_MIN_DOFS: usize = 20_000;

/// How to order a sparse Cholesky factorisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ordering {
    /// faer's approximate minimum degree.
    Amd,
    /// METIS multilevel nested dissection.
    NestedDissection,
    /// Nested dissection from [`ND_MIN_DOFS`] DOFs up, AMD below (or what
    /// `GEARFLEX_ORDERING` says).
    Auto,
}

impl Ordering {
    /// The ordering to use for `n` unknowns.
    pub fn resolve(self, n: usize) -> Ordering {
        match self {
            Ordering::Auto => match std::env::var("GEARFLEX_ORDERING").ok().as_deref() {
                Some("amd") => Ordering::Amd,
                Some("metis") | Some("nd") => Ordering::NestedDissection,
                _ if n >= ND_MIN_DOFS => Ordering::NestedDissection,
                _ => Ordering::Amd,
            },
            other => other,
        }
    }
}

/// True when `GEARFLEX_TIMING` is set (to anything but `0`).
pub fn timing_enabled() -> bool {
    std::env::var("GEARFLEX_TIMING").is_ok_and(|v| v != "0")
}

/// The nested-dissection permutation of the symmetric pattern `a` (either triangle or
/// both stored): `(forward, inverse)` with `forward[new] = old` and
/// `inverse[old] = new`.
pub fn nested_dissection(
    a: SymbolicSparseColMatRef<'_, usize>,
) -> Result<(Vec<usize>, Vec<usize>)> {
    let n = a.nrows();
    if n == 0 {
        return Ok((Vec::new(), Vec::new()));
    }
    let too_big = || {
        Error::Numerical(format!(
            "nested dissection: {n} unknowns exceed METIS's 32-bit indices"
        ))
    };
    // the adjacency of the symmetric graph, without the diagonal: count, then fill
    let mut deg = vec![0usize; n];
    for j in 0..n {
        for i in a.row_idx_of_col(j) {
            if i != j {
                deg[i] += 1;
                deg[j] += 1;
            }
        }
    }
    let mut xadj: Vec<usize> = Vec::with_capacity(n + 1);
    xadj.push(0);
    for d in &deg {
        xadj.push(xadj.last().copied().unwrap_or(0) + d);
    }
    let m = *xadj.last().unwrap_or(&0);
    let mut adj = Vec::new();
    adj.try_reserve_exact(m).map_err(|_| {
        Error::Numerical(format!(
            "nested dissection: out of memory for a graph of {m} edges"
        ))
    })?;
    adj.resize(m, 0usize);
    let mut at: Vec<usize> = xadj[..n].to_vec();
    for j in 0..n {
        for i in a.row_idx_of_col(j) {
            if i != j {
                adj[at[i]] = j;
                at[i] += 1;
                adj[at[j]] = i;
                at[j] += 1;
            }
        }
    }
    // a pattern that stores both triangles gives every edge twice: keep one of each
    let mut len = vec![0usize; n];
    for v in 0..n {
        let row = &mut adj[xadj[v]..xadj[v + 1]];
        // filled column by column from a pattern with sorted columns, the rows come
        // sorted already when one triangle is stored
        if !row.windows(2).all(|w| w[0] < w[1]) {
            row.sort_unstable();
        }
        let mut k = 0;
        for r in 0..row.len() {
            if r == 0 || row[r] != row[r - 1] {
                row[k] = row[r];
                k += 1;
            }
        }
        len[v] = k;
    }
    let row = |v: usize| &adj[xadj[v]..xadj[v] + len[v]];
    // supervariables: consecutive unknowns whose closed neighbourhoods are equal (the
    // three DOFs of a node) become one vertex, so METIS sees the node graph (a third of
    // the vertices, a ninth of the edges)
    let same = |u: usize, v: usize| {
        // N(u) + u == N(v) + v  <=>  v in N(u), and N(u) - v == N(v) - u
        let (a, b) = (row(u), row(v));
        a.len() == b.len()
            && a.binary_search(&v).is_ok()
            && a.iter()
                .filter(|&&x| x != v)
                .eq(b.iter().filter(|&&x| x != u))
    };
    let mut group = vec![0usize; n]; // unknown -> supervariable
    let mut first: Vec<usize> = Vec::new(); // supervariable -> its first unknown
    for v in 0..n {
        if v > 0 && same(v - 1, v) {
            group[v] = group[v - 1];
        } else {
            group[v] = first.len();
            first.push(v);
        }
    }
    let ns = first.len();
    first.push(n);
    let mut x32: Vec<metis_sys::idx_t> = Vec::with_capacity(ns + 1);
    let mut a32: Vec<metis_sys::idx_t> = Vec::new();
    x32.push(0);
    for g in 0..ns {
        let mut last = usize::MAX;
        for &u in row(first[g]) {
            let h = group[u];
            // rows are sorted and groups consecutive, so neighbours' groups come sorted
            if h != g && h != last {
                a32.push(metis_sys::idx_t::try_from(h).map_err(|_| too_big())?);
                last = h;
            }
        }
        x32.push(metis_sys::idx_t::try_from(a32.len()).map_err(|_| too_big())?);
    }
    drop(adj);
    let mut nv = metis_sys::idx_t::try_from(ns).map_err(|_| too_big())?;
    let mut options = [0 as metis_sys::idx_t; metis_sys::METIS_NOPTIONS as usize];
    let mut perm = vec![0 as metis_sys::idx_t; ns];
    let mut iperm = vec![0 as metis_sys::idx_t; ns];
    // SAFETY: every pointer is to a live buffer of the length METIS expects (nvtxs + 1
    // for xadj, xadj[nvtxs] for adjncy, nvtxs for perm and iperm, METIS_NOPTIONS for
    // options); METIS only reads the graph and writes perm and iperm.
    // METIS draws from one process-wide random generator: two calls at once (variants
    // of a sweep on rayon threads) interleave its draws and give orderings that differ
    // from run to run, so results differ in their last digits. One call at a time, each
    // from the same seed, makes every ordering repeatable.
    static METIS: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one_at_a_time = METIS.lock().unwrap_or_else(|p| p.into_inner());
    let rc = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        options[metis_sys::moptions_et_METIS_OPTION_NUMBERING as usize] = 0;
        options[metis_sys::moptions_et_METIS_OPTION_SEED as usize] = 1;
        metis_sys::METIS_NodeND(
            &mut nv,
            x32.as_mut_ptr(),
            a32.as_mut_ptr(),
            std::ptr::null_mut(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    if rc != metis_sys::rstatus_et_METIS_OK {
        return Err(Error::Numerical(format!(
            "nested dissection: METIS_NodeND failed (status {rc}) on {n} unknowns"
        )));
    }
    // METIS: A(perm, perm) is the reordered matrix, so perm[new] = old; each
    // supervariable expands to its unknowns, in their order
    let mut forward: Vec<usize> = Vec::with_capacity(n);
    for &g in &perm {
        let g = g as usize;
        if g >= ns {
            return Err(Error::Numerical(
                "nested dissection: METIS returned an inconsistent permutation".into(),
            ));
        }
        forward.extend(first[g]..first[g + 1]);
    }
    let mut inverse = vec![usize::MAX; n];
    for (k, &o) in forward.iter().enumerate() {
        if o < n {
            inverse[o] = k;
        }
    }
    if forward.len() != n
        || forward
            .iter()
            .enumerate()
            .any(|(k, &o)| o >= n || inverse[o] != k)
    {
        return Err(Error::Numerical(
            "nested dissection: METIS returned an inconsistent permutation".into(),
        ));
    }
    Ok((forward, inverse))
}
