//! `epicycle analyze`: indices, peaks, kinematic line match and figures of a measured
//! (or simulated) signal file.

//! The analysis itself is [`epicycle_report::analyze_file`]; this maps the arguments.

use epicycle_analysis as an;
use epicycle_report::{BaselineSource, BearingOptions, FigureFormat, ShaftSpeed, analyze_file};
use std::path::PathBuf;

/// Arguments of `epicycle analyze`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Signal file: .csv/.txt/.tsv, .mat (MAT v5), .uff/.unv (UFF 58/58b), .npz or .tdms.
    file: PathBuf,
    /// Channel (column, variable or record name; `group/channel` for TDMS); default: the
    /// first.
    #[arg(long)]
    channel: Option<String>,
    /// Sampling rate [Hz]; needed for MAT files and CSV files without a time column.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    fs: Option<f64>,
    /// Speed of the sun (motor) shaft [rpm]: enables the kinematic frequency table.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    rpm: Option<f64>,
    /// Parameter file for the tooth counts, planets and pole pairs (default: built-in).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Supply (stator) frequency [Hz], for the current sidebands.
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    supply: Option<f64>,
    /// Slip [-] (with the pole pairs of the parameters, gives the supply frequency).
    #[arg(long, conflicts_with = "supply")]
    slip: Option<f64>,
    /// Analysis band LO:HI [Hz]: zoomed (chirp-z) spectrum and peak search in the band,
    /// and the band-pass of the envelope.
    #[arg(long, value_parser = band)]
    band: Option<(f64, f64)>,
    /// Compute the short-time Fourier transform (spectrogram figure).
    #[arg(long)]
    stft: bool,
    /// STFT frame length [samples]; default: about 0.25 s, a power of two.
    #[arg(long, requires = "stft")]
    segment: Option<usize>,
    /// Compute the envelope spectrum.
    #[arg(long)]
    envelope: bool,
    /// Window: hann, flat-top or rectangular.
    #[arg(long, default_value = "hann")]
    window: an::Window,
    /// Number of strongest peaks to list.
    #[arg(long, default_value_t = 10)]
    peaks: usize,
    /// Matching tolerance of the expected lines [Hz]; default: 2 resolution bins (fs / samples).
    #[arg(long, value_parser = positive, allow_hyphen_values = true)]
    tolerance: Option<f64>,
    /// Compute the fast kurtogram and the envelope spectrum of its best band (with a
    /// bearing and a shaft speed: its fault lines marked).
    #[arg(long)]
    kurtogram: bool,
    /// Deepest kurtogram level; default: floor(log2 N) - 7, at most 8.
    #[arg(long, requires = "kurtogram")]
    levels: Option<usize>,
    /// Bearing of the kurtogram's lines: skf-6205, or N,d_mm,D_mm,angle_deg; default: the
    /// sun bearing of the parameters when --rpm is given.
    #[arg(long, alias = "bearing-geometry", value_parser = bearing_spec)]
    bearing: Option<BearingOptions>,
    /// Time-synchronous average: `shaft` (the default of a bare --tsa: the shaft whose
    /// speed comes from --tacho, --speed-channel, --rpm or the file's rpm scalar, with its
    /// residual and difference signals) or `planetary` (the windowed averages of the sun
    /// and each planet as they pass a sensor fixed on the ring; the speed is the sun's).
    #[arg(long, num_args = 0..=1, default_missing_value = "shaft", value_parser = ["shaft", "planetary"])]
    tsa: Option<String>,
    /// Samples per mesh period of --tsa planetary.
    #[arg(long, default_value_t = 16)]
    samples_per_tooth: usize,
    /// Width of the Hann window of --tsa planetary [mesh periods]; default: Zr / N.
    #[arg(long)]
    window_teeth: Option<f64>,
    /// Carrier angle [deg] from the first sample at which planet 1 passes the sensor
    /// (--tsa planetary). Default: from the `run.json` beside an epicycle signal file when
    /// the channel is one of its accelerometers (its angle and the planets' at the
    /// record's start), else 0.
    #[arg(long, allow_hyphen_values = true)]
    sensor_deg: Option<f64>,
    /// Tachometer channel of the same file (the shaft angle of --tsa and --order).
    #[arg(long)]
    tacho: Option<String>,
    /// Tachometer pulses per revolution.
    #[arg(long, default_value_t = 1, requires = "tacho")]
    pulses_per_rev: usize,
    /// Speed channel of the same file [rpm] (the shaft angle of --tsa and --order).
    #[arg(long, conflicts_with = "tacho")]
    speed_channel: Option<String>,
    /// Teeth of the gear on the averaged shaft (its mesh order); default: the sun's.
    #[arg(long)]
    shaft_teeth: Option<u32>,
    /// Gear indicators of the average (FM0, FM4, NA4, NB4, M6A, M8A, ...); implies --tsa.
    #[arg(long)]
    indicators: bool,
    /// Healthy (or first) record of the same channel, as a signal file: the trending
    /// baseline of --indicators' NA4 and NB4 (its residual and envelope variances), with
    /// its shaft angle from the same --tacho or --speed-channel of that file, else --rpm.
    #[arg(long, requires = "indicators")]
    baseline: Option<PathBuf>,
    /// Order spectrum and order map (speed as for --tsa).
    #[arg(long)]
    order: bool,
    /// Real and power cepstra, and the strongest rahmonics.
    #[arg(long)]
    cepstrum: bool,
    /// Folder for the figures (created if needed); no figures without it. It replaces only
    /// an earlier analyze folder (one with epicycle-study.json) or an empty folder
    #[arg(long)]
    out: Option<PathBuf>,
    /// Replace whatever is at the --out folder.
    #[arg(long)]
    force: bool,
    /// Figure format: png, svg or both.
    #[arg(long, default_value = "png", value_parser = ["png", "svg", "both"])]
    format: String,
    /// Print the results as JSON.
    #[arg(long)]
    json: bool,
    /// Memory limit (bytes, or with K, M, G, T: `4G`): the file as read and the
    /// analysis's estimated peak keep to it; default: EPICYCLE_MAX_MEMORY, else half of
    /// the machine's memory.
    #[arg(long, value_parser = super::parse_size)]
    max_memory: Option<f64>,
}

fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("must be positive, got {s}"))
    }
}

fn bearing_spec(s: &str) -> Result<BearingOptions, String> {
    s.parse()
}

fn band(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("expected LO:HI in Hz, got `{s}`"))?;
    let lo: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("`{a}` is not a number"))?;
    let hi: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("`{b}` is not a number"))?;
    if lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo {
        Ok((lo, hi))
    } else {
        Err(format!("need 0 <= LO < HI, got {lo}:{hi}"))
    }
}

/// The library's option names and the flags that set them.
const FLAGS: &[(&str, &str)] = &[
    ("fs_hz", "--fs"),
    ("rpm", "--rpm"),
    ("supply_hz", "--supply"),
    ("band_hz", "--band"),
    ("peaks", "--peaks"),
    ("tolerance_hz", "--tolerance"),
    ("kurtogram", "--kurtogram"),
    ("kurtogram_levels", "--levels"),
    ("bearing", "--bearing"),
    ("tsa", "--tsa"),
    ("tacho", "--tacho"),
    ("pulses_per_rev", "--pulses-per-rev"),
    ("speed_channel", "--speed-channel"),
    ("speed", "--speed-channel"),
    ("shaft_teeth", "--shaft-teeth"),
    ("samples_per_tooth", "--samples-per-tooth"),
    ("window_teeth", "--window-teeth"),
    ("order", "--order"),
    ("baseline", "--baseline"),
];

/// Run the analysis and print the report.
pub fn run(a: Args) -> miette::Result<()> {
    // the parameters give the tooth counts, pole pairs and bearing of the expected lines
    // A parameter file given is read and checked even where no option uses it: a
    // missing or invalid file is an error, not silently ignored.
    let loaded = super::load(a.config.as_deref())?;
    super::max_memory(a.max_memory)?;
    let err = |e| super::study_error(e, &loaded, FLAGS);
    let request = epicycle::AnalysisRequest {
        window: a.window,
        band_hz: a.band,
        envelope: a.envelope,
        stft: a.stft,
        segment: a.segment,
        peaks: a.peaks,
        rpm: a.rpm,
        supply_hz: a.supply,
        slip: a.slip,
        tolerance_hz: a.tolerance,
        signal_kind: None,
        kurtogram: a.kurtogram,
        kurtogram_levels: a.levels,
        bearing: a.bearing,
        shaft: match (a.tacho, a.speed_channel) {
            (Some(channel), _) => Some(ShaftSpeed::TachoChannel {
                channel,
                pulses_per_rev: a.pulses_per_rev,
            }),
            (None, Some(channel)) => Some(ShaftSpeed::SpeedChannel { channel }),
            (None, None) => None,
        },
        tsa: a.tsa.as_deref().map(|t| {
            if t == "planetary" {
                epicycle::Tsa::Planetary
            } else {
                epicycle::Tsa::Shaft
            }
        }),
        indicators: a.indicators,
        shaft_teeth: a.shaft_teeth,
        samples_per_tooth: a.samples_per_tooth,
        window_teeth: a.window_teeth,
        sensor_deg: a.sensor_deg,
        baseline: a.baseline.map(BaselineSource::File),
        order: a.order,
        cepstrum: a.cepstrum,
    };
    let opts = request.options_for_file(&loaded.config, &a.file, a.channel.as_deref());
    let mut study = analyze_file(&a.file, a.channel.as_deref(), a.fs, &opts).map_err(err)?;
    if let Some(dir) = &a.out {
        let formats: &[FigureFormat] = match a.format.as_str() {
            "svg" => &[FigureFormat::Svg],
            "both" => &[FigureFormat::Png, FigureFormat::Svg],
            _ => &[FigureFormat::Png],
        };
        study.write(dir, formats, a.force).map_err(err)?;
    }
    super::emit(a.json, &study.summary, |s| s.text())
}
