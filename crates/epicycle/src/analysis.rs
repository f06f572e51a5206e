//! What a shell asks of an analysis (`epicycle analyze`, `epicycle.analyze`), in the
//! terms its users give (a shaft speed in rpm, a sensor angle in degrees, which TSA), and
//! the analysis options of `epicycle-report` it makes with the parameters' gear set,
//! motor and bearing: one mapping for both shells.

use epicycle_analysis::Window;
use epicycle_params::Config;
use epicycle_report::{
    AnalyzeOptions, BaselineSource, BearingOptions, KinematicsOptions, PlanetaryChoice, ShaftSpeed,
    SignalKind, TsaChoice,
};
use std::path::Path;

/// Which time-synchronous average.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tsa {
    /// The average over the revolutions of one shaft, with its residual and difference.
    Shaft,
    /// The windowed averages of the sun and each planet as they pass a sensor fixed on
    /// the ring (the speed is the sun's).
    Planetary,
}

impl std::str::FromStr for Tsa {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "shaft" => Ok(Tsa::Shaft),
            "planetary" => Ok(Tsa::Planetary),
            other => Err(format!(
                "unknown `{other}`: give \"shaft\" or \"planetary\""
            )),
        }
    }
}

/// An analysis as a user asks for it.
#[derive(Debug, Clone)]
pub struct AnalysisRequest {
    /// Window of the spectra.
    pub window: Window,
    /// Analysis band [Hz]: zoomed spectrum, peak search and the envelope's band-pass.
    pub band_hz: Option<(f64, f64)>,
    /// Compute the envelope spectrum.
    pub envelope: bool,
    /// Compute the short-time Fourier transform.
    pub stft: bool,
    /// STFT frame length [samples] (`None`: about 0.25 s, a power of two).
    pub segment: Option<usize>,
    /// Number of strongest peaks to list.
    pub peaks: usize,
    /// Speed of the sun (motor) shaft [rpm]: the table of expected lines of the
    /// parameters' gearbox, motor and sun bearing.
    pub rpm: Option<f64>,
    /// Supply (stator) frequency [Hz], for the current lines.
    pub supply_hz: Option<f64>,
    /// Slip [-] (with the parameters' pole pairs, the supply frequency).
    pub slip: Option<f64>,
    /// Match tolerance of the expected lines [Hz] (`None`: two resolution bins).
    pub tolerance_hz: Option<f64>,
    /// The line table's kind of signal (`None`: from the channel's unit).
    pub signal_kind: Option<SignalKind>,
    /// Compute the fast kurtogram and the envelope spectrum of its best band.
    pub kurtogram: bool,
    /// Deepest kurtogram level.
    pub kurtogram_levels: Option<usize>,
    /// The bearing whose lines the kurtogram's envelope marks (`None`: the sun bearing
    /// when `rpm` is given).
    pub bearing: Option<BearingOptions>,
    /// Where the shaft speed of the TSA, the orders and the bearing lines comes from.
    pub shaft: Option<ShaftSpeed>,
    /// The time-synchronous average (`indicators` implies [`Tsa::Shaft`] when `None`).
    pub tsa: Option<Tsa>,
    /// The gear indicators of the average.
    pub indicators: bool,
    /// Teeth of the gear on the averaged shaft (`None`: the parameters' sun).
    pub shaft_teeth: Option<u32>,
    /// Samples per mesh period of the planetary TSA.
    pub samples_per_tooth: usize,
    /// Width of the planetary TSA's Hann window [mesh periods] (`None`: Zr / N).
    pub window_teeth: Option<f64>,
    /// Carrier angle [deg] from the first sample at which planet 1 passes the sensor
    /// (`None`: from the `run.json` beside an epicycle signal file, else 0).
    pub sensor_deg: Option<f64>,
    /// The trending baseline of NA4 and NB4.
    pub baseline: Option<BaselineSource>,
    /// Compute the order spectrum and the order map.
    pub order: bool,
    /// Compute the real and power cepstra.
    pub cepstrum: bool,
}

impl Default for AnalysisRequest {
    fn default() -> Self {
        let d = AnalyzeOptions::default();
        Self {
            window: d.window,
            band_hz: d.band_hz,
            envelope: d.envelope,
            stft: d.stft,
            segment: d.segment,
            peaks: d.peaks,
            rpm: None,
            supply_hz: None,
            slip: None,
            tolerance_hz: None,
            signal_kind: None,
            kurtogram: d.kurtogram,
            kurtogram_levels: d.kurtogram_levels,
            bearing: None,
            shaft: None,
            tsa: None,
            indicators: false,
            shaft_teeth: None,
            samples_per_tooth: 16,
            window_teeth: None,
            sensor_deg: None,
            baseline: None,
            order: d.order,
            cepstrum: d.cepstrum,
        }
    }
}

impl AnalysisRequest {
    /// The options of a signal in memory, with the gear set, motor and bearing of
    /// `config` (the sensor angle, when not given, is 0).
    pub fn options(self, config: &Config) -> AnalyzeOptions {
        self.options_with_sensor(config, None)
    }

    /// The options of the channel `channel` of the signal file `file`: as
    /// [`options`](Self::options), the sensor angle, when not given, from the `run.json`
    /// beside an epicycle signal file ([`sensor_deg_from_run`]).
    pub fn options_for_file(
        self,
        config: &Config,
        file: &Path,
        channel: Option<&str>,
    ) -> AnalyzeOptions {
        let from_run = self
            .sensor_deg
            .is_none()
            .then(|| sensor_deg_from_run(file, channel))
            .flatten();
        self.options_with_sensor(config, from_run)
    }

    fn options_with_sensor(self, config: &Config, from_run: Option<f64>) -> AnalyzeOptions {
        let tsa = self.tsa.or(self.indicators.then_some(Tsa::Shaft));
        let sensor_deg = self.sensor_deg.or(from_run).unwrap_or(0.0);
        AnalyzeOptions {
            window: self.window,
            band_hz: self.band_hz,
            envelope: self.envelope,
            stft: self.stft,
            segment: self.segment,
            peaks: self.peaks,
            kinematics: self.rpm.map(|rpm| KinematicsOptions {
                supply_hz: self.supply_hz,
                slip: self.slip,
                tolerance_hz: self.tolerance_hz,
                signal_kind: self.signal_kind,
                ..KinematicsOptions::from_config(config, rpm)
            }),
            kurtogram: self.kurtogram,
            kurtogram_levels: self.kurtogram_levels,
            bearing: self.bearing,
            shaft: self.shaft,
            tsa: tsa.map(|kind| TsaChoice {
                teeth: self
                    .shaft_teeth
                    .unwrap_or(TsaChoice::from_config(config).teeth),
                indicators: self.indicators,
                planetary: (kind == Tsa::Planetary).then(|| PlanetaryChoice {
                    samples_per_tooth: self.samples_per_tooth,
                    window_teeth: self.window_teeth,
                    sensor_rev: sensor_deg / 360.0,
                    ..PlanetaryChoice::from_config(config)
                }),
            }),
            baseline: self.baseline,
            order: self.order,
            cepstrum: self.cepstrum,
        }
    }
}

/// The carrier angle [deg] from the first sample at which planet 1 passes the sensor of
/// `channel`, from the `run.json` beside the epicycle signal file `file`: the sensor's
/// `angle_deg` theta_s and planet 1's fixed-frame angle phi_1 at the record's first
/// sample (`planet_angles_at_start_deg`) give (theta_s - phi_1) mod 360 (the carrier turns
/// counter-clockwise, the planets with it). `None` when there is no such file, or the
/// channel is not one of its accelerometers.
pub fn sensor_deg_from_run(file: &Path, channel: Option<&str>) -> Option<f64> {
    let text = std::fs::read_to_string(file.with_file_name("run.json")).ok()?;
    let run: serde_json::Value = serde_json::from_str(&text).ok()?;
    let channel = channel?;
    let sensor = run["parameters"]["sensors"]
        .as_array()?
        .iter()
        .find(|s| s["name"] == channel && s["kind"] == "accelerometer")?;
    let theta_s = sensor["angle_deg"].as_f64()?;
    let phi_1 = run["planet_angles_at_start_deg"].get(0)?.as_f64()?;
    Some((theta_s - phi_1).rem_euclid(360.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indicators_imply_the_shaft_average_of_the_suns_teeth() {
        let cfg = Config::default();
        let opts = AnalysisRequest {
            indicators: true,
            ..AnalysisRequest::default()
        }
        .options(&cfg);
        let tsa = opts.tsa.unwrap();
        assert!(tsa.indicators && tsa.planetary.is_none());
        assert_eq!(tsa.teeth, cfg.gear.sun.teeth);
        assert!(AnalysisRequest::default().options(&cfg).tsa.is_none());
    }

    #[test]
    fn the_sensor_angle_comes_from_the_run_beside_the_file_unless_given() {
        let dir = tempfile::tempdir().unwrap();
        let run = serde_json::json!({
            "parameters": { "sensors": [
                { "name": "acc", "kind": "accelerometer", "angle_deg": 30.0 },
                { "name": "ias", "kind": "encoder" },
            ] },
            "planet_angles_at_start_deg": [90.0, 210.0, 330.0],
        });
        std::fs::write(dir.path().join("run.json"), run.to_string()).unwrap();
        let file = dir.path().join("signals.npz");
        assert_eq!(sensor_deg_from_run(&file, Some("acc")), Some(300.0));
        assert_eq!(sensor_deg_from_run(&file, Some("ias")), None);
        assert_eq!(sensor_deg_from_run(&file, None), None);
        let request = |sensor_deg| AnalysisRequest {
            tsa: Some(Tsa::Planetary),
            sensor_deg,
            ..AnalysisRequest::default()
        };
        let rev = |o: AnalyzeOptions| o.tsa.unwrap().planetary.unwrap().sensor_rev;
        let cfg = Config::default();
        assert_eq!(
            rev(request(None).options_for_file(&cfg, &file, Some("acc"))),
            300.0 / 360.0
        );
        assert_eq!(
            rev(request(Some(45.0)).options_for_file(&cfg, &file, Some("acc"))),
            0.125
        );
        assert_eq!(rev(request(None).options(&cfg)), 0.0);
    }
}
