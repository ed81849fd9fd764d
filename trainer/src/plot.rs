//! The predicted-vs-true plot written next to a model.
use crate::data::Dataset;
use crate::train::TrainReport;
use crate::TrainError;
use foresight_gnn::Normaliser;
use foresight_render::plot::{Chart, Mark, Series};

/// PNG bytes: predicted against true V_AP for training and held-out records, with y = x.
pub fn predicted_vs_true(
    norm: &Normaliser,
    data: &Dataset,
    train: (&[usize], &[f32]),
    val: (&[usize], &[f32]),
    report: &TrainReport,
) -> Result<Vec<u8>, TrainError> {
    let points = |(idx, pred): (&[usize], &[f32])| -> Vec<(f64, f64)> {
        idx.iter()
            .zip(pred)
            .map(|(&i, &p)| (data.examples[i].label, norm.denormalise_label(p)))
            .collect()
    };
    let mut series = vec![Series {
        name: format!(
            "train: {} records, MAE {:.1}",
            report.train_records, report.train_mae
        ),
        points: points(train),
        mark: Mark::Dots,
    }];
    if let Some(v) = report.val_mae {
        series.push(Series {
            name: format!(
                "held-out environments: {} records, MAE {:.1} ({:.2}% of mean)",
                report.val_records,
                v,
                report.val_mae_pct.unwrap_or(f64::NAN)
            ),
            points: points(val),
            mark: Mark::Dots,
        });
    }
    let chart = Chart {
        title: format!("V_AP: predicted vs true ({})", data.domain.as_str()),
        x_label: "true expected cost of the next task".into(),
        y_label: "predicted".into(),
        series,
        diagonal: true,
    };
    chart
        .to_png()
        .map_err(|e| TrainError::Config(format!("cannot draw the plot: {e}")))
}
