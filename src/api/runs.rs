//! The run paths of [`super::Model::run`], one per model kind: each returns the run's
//! columns with their units and its summary figures.

use super::*;

impl Model {
    pub(super) fn run_runup(&self, opts: &RunOptions) -> Result<(Vec<Column>, Vec<Figure>)> {
        let model = self.runup_file()?;
        let c = crate::job::compute(&model, &opts.progress)?;
        let every = c.csv_every;
        let pick = |v: &[f64]| v.iter().step_by(every).copied().collect::<Vec<f64>>();
        let mut cols = vec![
            Column {
                name: "time".into(),
                unit: "s".into(),
                values: pick(&c.output.time_s),
            },
            Column {
                name: "speed:reference".into(),
                unit: "rpm".into(),
                values: pick(&c.output.speed_rpm),
            },
        ];
        let mut summary = Vec::new();
        let (df, rpm) = c.df_max();
        summary.push(fig("df_max", "-", df));
        summary.push(fig("df_max_rpm", "rpm", rpm));
        summary.push(fig(
            "separated_fraction",
            "-",
            c.output.separated_steps as f64 / c.config.steps().max(1) as f64,
        ));
        for (j, m) in c.system.meshes.iter().enumerate() {
            let net = c.net_force_n(j);
            summary.push(fig(
                &format!("max:force:{}", m.name),
                "N",
                net.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            ));
            cols.push(Column {
                name: format!("force:{}", m.name),
                unit: "N".into(),
                values: pick(&net),
            });
            cols.push(Column {
                name: format!("stiffness:{}", m.name),
                unit: "N/m".into(),
                values: pick(&c.output.stiffness_n_per_m[j]),
            });
        }
        for (sp, v) in c.system.probes.iter().zip(&c.output.probes) {
            use crate::system::model::ProbeSpec;
            // the assembled probes' order is the system's: match the file's by name
            let p = model
                .probes
                .iter()
                .find(|q| q.name() == sp.name)
                .ok_or_else(|| Error::param(&sp.name, "a probe the model file does not declare"))?;
            let unit = match p {
                ProbeSpec::Displacement { dof, .. } if dof.starts_with('r') => "rad",
                ProbeSpec::Displacement { .. } | ProbeSpec::TangentialDisplacement { .. } => "m",
                ProbeSpec::ShaftTorque { .. } => "N m",
                ProbeSpec::BearingRadialForce { .. } => "N",
            };
            summary.push(fig(
                &format!("max_abs:{}", p.name()),
                unit,
                v.iter().fold(0.0f64, |a, x| a.max(x.abs())),
            ));
            cols.push(Column {
                name: p.name().to_string(),
                unit: unit.into(),
                values: pick(v),
            });
        }
        Ok((cols, summary))
    }

    pub(super) fn run_drivetrain(&self, opts: &RunOptions) -> Result<(Vec<Column>, Vec<Figure>)> {
        use crate::torsional::sim::{simulate, SimSettings};
        let spec = self.drivetrain()?;
        let duration = opts.duration_s.unwrap_or(0.2);
        let dt = opts.output_step_s.unwrap_or(1e-4);
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(Error::param("duration_s", "must be positive [s]"));
        }
        if !(dt > 0.0 && dt.is_finite()) {
            return Err(Error::param("output_step_s", "must be positive [s]"));
        }
        let mut settings = SimSettings::for_model(&spec, duration, dt, opts.step_s);
        settings.progress = opts.progress.clone();
        let r = simulate(&spec, &settings)?;
        let mut cols = vec![Column {
            name: "time".into(),
            unit: "s".into(),
            values: r.time_s.clone(),
        }];
        cols.extend(r.names.iter().zip(&r.columns).map(|(n, v)| Column {
            name: n.clone(),
            unit: unit_of(n).into(),
            values: v.clone(),
        }));
        let mut summary = column_figures(&cols[1..]);
        summary.push(fig("energy_residual", "J", r.energy.residual_j()));
        Ok((cols, summary))
    }

    pub(super) fn run_train(&self, opts: &RunOptions) -> Result<(Vec<Column>, Vec<Figure>)> {
        use crate::train::{compare, Train, TrainSpec};
        let train = Train::new(&TrainSpec::parse(&self.text, &self.file)?)?;
        let model = train.complete_model()?;
        let default = compare::Scenario::default();
        let duration = opts.duration_s.unwrap_or(0.2);
        if !(duration > 0.0 && duration.is_finite()) {
            return Err(Error::param("duration_s", "must be positive [s]"));
        }
        let sc = compare::Scenario {
            duration_s: duration,
            dt_s: opts.step_s.unwrap_or(default.dt_s),
            settle_s: default.settle_s.min(0.5 * duration),
            load_step: default.load_step.filter(|(t, _)| *t < duration),
            ..default
        };
        let r = compare::run_model(&train, &model, &sc)?;
        let mut cols = vec![
            Column {
                name: "time".into(),
                unit: "s".into(),
                values: r.t_s.clone(),
            },
            Column {
                name: "speed:motor".into(),
                unit: "rad/s".into(),
                values: r.motor_speed_rad_s.clone(),
            },
            Column {
                name: "torque:connecting".into(),
                unit: "N m".into(),
                values: r.connecting_torque_nm.clone(),
            },
        ];
        cols.extend(
            model
                .meshes
                .iter()
                .zip(&r.mesh_force_n)
                .map(|(m, v)| Column {
                    name: format!("force:{}", m.name),
                    unit: "N".into(),
                    values: v.clone(),
                }),
        );
        let summary = column_figures(&cols[1..]);
        Ok((cols, summary))
    }

    pub(super) fn run_pair(&self, opts: &RunOptions) -> Result<(Vec<Column>, Vec<Figure>)> {
        if opts.duration_s.is_some() || opts.step_s.is_some() || opts.output_step_s.is_some() {
            return Err(Error::param(
                "duration_s / step_s",
                "a gear pair is not simulated in time; give torques_nm",
            ));
        }
        let torques = opts
            .torques_nm
            .clone()
            .unwrap_or_else(|| vec![50.0, 100.0, 250.0]);
        let pf = crate::tooth::tables::PairFile::parse(&self.text, &self.file)?;
        opts.progress
            .stage("STE tables", torques.len() as u64, "torques");
        let (_, t) = pf.compute(&torques).map_err(|e| match e {
            Error::Parameter { name, reason } => Error::Parameter {
                name: format!("{}: {name}", self.file),
                reason,
            },
            other => other,
        })?;
        opts.progress.finish();
        let mut cols = vec![Column {
            name: "position".into(),
            unit: "mesh cycles".into(),
            values: t.positions.clone(),
        }];
        let mut summary = vec![fig("contact_ratio", "-", t.contact_ratio)];
        for (i, tq) in t.torques_nm.iter().enumerate() {
            let tag = format!("{}Nm", crate::api::short_number(*tq));
            cols.push(Column {
                name: format!("ste:{tag}"),
                unit: "m".into(),
                values: t.ste_m[i].clone(),
            });
            cols.push(Column {
                name: format!("stiffness:{tag}"),
                unit: "N/m".into(),
                values: t.k_n_per_m[i].clone(),
            });
            summary.push(fig(
                &format!("mean_stiffness:{tag}"),
                "N/m",
                t.mean_stiffness(i),
            ));
            summary.push(fig(&format!("ste_ptp:{tag}"), "m", t.ste_peak_to_peak(i)));
        }
        Ok((cols, summary))
    }
}

fn fig(name: &str, unit: &str, value: f64) -> Figure {
    Figure {
        name: name.into(),
        unit: unit.into(),
        value,
    }
}

/// `max:`, `min:` and `mean:` of every column but angles (which only grow).
fn column_figures(cols: &[Column]) -> Vec<Figure> {
    let mut out = Vec::new();
    for c in cols.iter().filter(|c| !c.name.starts_with("angle:")) {
        if c.values.is_empty() {
            continue;
        }
        let max = c.values.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = c.values.iter().cloned().fold(f64::INFINITY, f64::min);
        let mean = c.values.iter().sum::<f64>() / c.values.len() as f64;
        out.push(fig(&format!("max:{}", c.name), &c.unit, max));
        out.push(fig(&format!("min:{}", c.name), &c.unit, min));
        out.push(fig(&format!("mean:{}", c.name), &c.unit, mean));
    }
    out
}
