//! The paper's Table 11 queries classified for k = 1, 2, 3, 5, 10 beside its Tables 12-13.

use crate::health::classify::dataset::Row;
use crate::health::classify::knn::{FeatureMap, Knn, TieRule};
use crate::health::classify::protocol::Protocol;
use crate::health::features::class::HealthClass;
use serde::{Deserialize, Serialize};

/// The paper's queries and predictions, compiled in.
pub const PAPER_QUERIES_TOML: &str = include_str!("../../../assets/paper_queries.toml");

#[derive(Debug, Deserialize)]
struct File {
    queries: QueryTable,
}

#[derive(Debug, Deserialize)]
struct QueryTable {
    k: Vec<usize>,
    rows: Vec<QueryRow>,
}

#[derive(Debug, Deserialize)]
struct QueryRow {
    rpm: f64,
    iq: f64,
    predicted: Vec<String>,
}

/// One query's predictions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QueryResult {
    /// Query number (Table 11).
    pub query: usize,
    /// Demand speed, rpm.
    pub rpm: f64,
    /// Peak Iq, A.
    pub iq: f64,
    /// The paper's predictions, one per k.
    pub paper: Vec<HealthClass>,
    /// The twin-trained model's predictions, one per k.
    pub twin: Vec<HealthClass>,
    /// What the paper's own Tables 4-10 say, one per k: the same k-NN trained on their cells.
    pub tables: Vec<HealthClass>,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QueryComparison {
    /// Neighbourhood sizes.
    pub k: Vec<usize>,
    /// Per query.
    pub rows: Vec<QueryResult>,
    /// Predictions equal to the paper's, out of `total`.
    pub agree: usize,
    /// Predictions compared.
    pub total: usize,
    /// The paper's predictions its own tables support (the tables' k-NN gives the same), out
    /// of `total`.
    pub paper_supported: usize,
    /// The twin's predictions the paper's tables support, out of `total`.
    pub twin_supported: usize,
}

/// The class the paper gives a published cell of table `table`: Tables 4-5 healthy, 6-7
/// degrading, 8-9 faulty, Table 10 by the state its row names.
fn table_class(table: u32, state: Option<&str>) -> HealthClass {
    match (table, state) {
        (_, Some(s)) => s.chars().next().and_then(HealthClass::from_letter).expect("a state names H, D or F"),
        (4 | 5, _) => HealthClass::Healthy,
        (6 | 7, _) => HealthClass::Degrading,
        _ => HealthClass::Faulty,
    }
}

/// Classifies the paper's queries with models trained on `rows` (paper protocol); `None` if no
/// row has a steady-state peak to train on.
pub fn compare(rows: &[Row], tie: TieRule) -> Option<QueryComparison> {
    let f: File = toml::from_str(PAPER_QUERIES_TOML).expect("assets/paper_queries.toml is valid");
    let models =
        f.queries.k.iter().map(|&k| Protocol::Paper.fit(rows, k, tie)).collect::<Option<Vec<_>>>()?;
    // The paper's protocol (raw [rpm, Iq], Euclidean) on the paper's own published cells.
    let cells = crate::analysis::reproduce::published_cells();
    let x: Vec<Vec<f64>> = cells.iter().map(|c| vec![c.1, c.2]).collect();
    let y: Vec<HealthClass> = cells.iter().map(|c| table_class(c.0, c.3.as_deref())).collect();
    let tables: Vec<Knn> = f.queries.k.iter().map(|&k| Knn::fit(&x, &y, k, tie, FeatureMap::Raw)).collect();
    let (mut agree, mut total, mut paper_supported, mut twin_supported) = (0, 0, 0, 0);
    let results = f
        .queries
        .rows
        .iter()
        .enumerate()
        .map(|(i, q)| {
            let paper: Vec<HealthClass> = q
                .predicted
                .iter()
                .map(|s| s.chars().next().and_then(HealthClass::from_letter).expect("H, D or F"))
                .collect();
            let twin: Vec<HealthClass> = models.iter().map(|m| m.predict(&[q.rpm, q.iq]).class).collect();
            let said: Vec<HealthClass> = tables.iter().map(|m| m.predict(&[q.rpm, q.iq]).class).collect();
            let same = |a: &[HealthClass]| a.iter().zip(&said).filter(|(a, b)| a == b).count();
            agree += paper.iter().zip(&twin).filter(|(a, b)| a == b).count();
            (paper_supported, twin_supported) =
                (paper_supported + same(&paper), twin_supported + same(&twin));
            total += paper.len();
            QueryResult { query: i + 1, rpm: q.rpm, iq: q.iq, paper, twin, tables: said }
        })
        .collect();
    Some(QueryComparison { k: f.queries.k, rows: results, agree, total, paper_supported, twin_supported })
}

impl QueryComparison {
    /// How many of the paper's Faulty predictions the twin's model repeats, out of how many.
    pub fn faulty_agreement(&self) -> (usize, usize) {
        let pairs = self.rows.iter().flat_map(|r| r.paper.iter().zip(&r.twin));
        let faulty: Vec<_> = pairs.filter(|(p, _)| **p == HealthClass::Faulty).collect();
        (faulty.iter().filter(|(p, t)| p == t).count(), faulty.len())
    }
}

/// The paper's published accuracy (section 3.2; validation not stated), 0-1.
pub fn paper_accuracy() -> f64 {
    let v: toml::Table = toml::from_str(PAPER_QUERIES_TOML).expect("valid");
    v["classification"]["accuracy"].as_float().expect("accuracy is a number")
}
