//! The trajectory kept in memory, with the columns of [`BUFFER_COLUMNS`].

use super::channels::{BUFFER_COLUMNS, BufferColumn, Tick, Value};
use crate::{Observer, Sample};

/// The values of one buffer column over the run.
#[derive(Debug, Clone, PartialEq)]
pub enum ColumnData {
    /// Numbers, row-major: `width` values per tick (integers and booleans as 0 / 1 are
    /// numbers too).
    Numbers {
        /// Values per tick (the column's number of fields).
        width: usize,
        /// The values, tick after tick.
        values: Vec<f64>,
    },
    /// One text per tick (e.g. the guidance phase).
    Text(Vec<&'static str>),
}

impl ColumnData {
    fn empty(column: &BufferColumn) -> Self {
        match column.fields.first().map(|f| f.kind) {
            Some(super::FieldKind::String) => Self::Text(Vec::new()),
            _ => Self::Numbers {
                width: column.fields.len(),
                values: Vec::new(),
            },
        }
    }

    fn push(&mut self, value: Value) {
        match (self, value) {
            (Self::Text(t), Value::Str(s)) => t.push(s),
            (Self::Numbers { values, .. }, Value::Num(x)) => values.push(x),
            (Self::Numbers { values, .. }, Value::Int(n)) => values.push(n as f64),
            (Self::Numbers { values, .. }, Value::Bool(b)) => values.push(f64::from(u8::from(b))),
            (column, value) => {
                unreachable!("a buffer column mixes types: {column:?} and {value:?}")
            }
        }
    }
}

/// The trajectory kept in memory, one entry per GNC tick (for the Python bindings and tests):
/// the columns of [`BUFFER_COLUMNS`], in SI units with angles in radians; vectors are NED at
/// the target (m, m/s) unless their key says body.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryBuffer {
    /// One entry per column of [`BUFFER_COLUMNS`], in its order.
    data: Vec<ColumnData>,
    ticks: usize,
    plans: Vec<RecordedPlan>,
}

/// A guidance plan as the GNC made it in flight.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedPlan {
    /// Time of the tick that made the plan, s.
    pub time_s: f64,
    /// Its waypoints in flight order (north and east of the target, m; spherical altitude, m;
    /// planned time of passage, s).
    pub waypoints: Vec<gnc::Waypoint>,
}

impl Default for TrajectoryBuffer {
    fn default() -> Self {
        Self {
            data: BUFFER_COLUMNS.iter().map(ColumnData::empty).collect(),
            ticks: 0,
            plans: Vec::new(),
        }
    }
}

impl TrajectoryBuffer {
    /// Number of ticks recorded.
    pub fn len(&self) -> usize {
        self.ticks
    }

    /// Whether nothing was recorded.
    pub fn is_empty(&self) -> bool {
        self.ticks == 0
    }

    /// The columns with their values, in the order of [`BUFFER_COLUMNS`].
    pub fn columns(&self) -> impl Iterator<Item = (&'static BufferColumn, &ColumnData)> {
        BUFFER_COLUMNS.iter().zip(&self.data)
    }

    /// The plans the GNC made, in time order (the first at deployment, then every replan).
    pub fn plans(&self) -> &[RecordedPlan] {
        &self.plans
    }

    /// The values of the column `key`, if there is one.
    pub fn column(&self, key: &str) -> Option<&ColumnData> {
        self.columns().find(|(c, _)| c.key == key).map(|(_, d)| d)
    }
}

impl Observer for TrajectoryBuffer {
    fn sample(&mut self, s: &Sample<'_>) {
        let tick = Tick::new(s);
        for (column, data) in BUFFER_COLUMNS.iter().zip(&mut self.data) {
            for field in column.fields {
                data.push(field.si(&tick));
            }
        }
        self.ticks += 1;
    }

    fn plan(&mut self, time_s: f64, waypoints: &[gnc::Waypoint]) {
        self.plans.push(RecordedPlan {
            time_s,
            waypoints: waypoints.to_vec(),
        });
    }
}
