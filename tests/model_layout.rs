//! The model file's layout, pinned: the session fields `model save` writes and the serde
//! formats of every type among them, traced (serde-reflection) and kept as a snapshot named
//! after `model_file::FORMAT_VERSION`. A change to a saved type's fields changes the trace,
//! and this test fails until the version is raised (which starts a new snapshot), so that no
//! build misreads another's model file.

use impact::commands::SampleState;
use impact::commands::grain::Grain;
use impact::output::model_file::FORMAT_VERSION;
use impact::probes::drops::DropSeries;
use impact::zones::Zones;
use impact_dem::World;
use impact_grains::{GrainTemplate, SieveTable};
use impact_lang::Value;
use serde_reflection::{Tracer, TracerConfig};

#[test]
fn the_model_file_layout_is_pinned_to_its_version() {
    let mut tracer = Tracer::new(TracerConfig::default());
    let trace = |t: &mut Tracer| -> serde_reflection::Result<()> {
        t.trace_simple_type::<World>()?;
        t.trace_simple_type::<Zones>()?;
        t.trace_simple_type::<GrainTemplate>()?;
        t.trace_simple_type::<Grain>()?;
        t.trace_simple_type::<SieveTable>()?;
        t.trace_simple_type::<SampleState>()?;
        t.trace_simple_type::<DropSeries>()?;
        t.trace_simple_type::<Value>()?;
        // The enums inside them, each traced on its own so that all its variants are seen.
        t.trace_simple_type::<impact_dem::BreakMode>()?;
        t.trace_simple_type::<impact_dem::trimesh::ContactFeature>()?;
        t.trace_simple_type::<impact::zones::CoupledSurface>()?;
        t.trace_simple_type::<impact::commands::grain::GrainKind>()?;
        t.trace_simple_type::<impact_continuum::model::Integration>()?;
        t.trace_simple_type::<impact_dem::ModelKind>()?;
        t.trace_simple_type::<impact_dem::PairLaw>()?;
        t.trace_simple_type::<impact_continuum::material::SavedModel>()?;
        t.trace_simple_type::<impact_dem::trimesh::TriangleFeature>()?;
        t.trace_simple_type::<impact_dem::WallShape>()?;
        t.trace_simple_type::<impact::zones::ZoneModelSpec>()?;
        Ok(())
    };
    trace(&mut tracer).unwrap_or_else(|e| panic!("tracing the saved types: {e}"));
    let registry = tracer.registry().unwrap_or_else(|e| panic!("an incompletely traced type: {e}"));
    assert!(registry.contains_key("World") && registry.contains_key("BondSet"), "{:?}", registry.keys());
    // The session fields in file order, then one line a type, in name order.
    let fields = impact::commands::model_io::saved_fields().join(", ");
    let types: String = registry.iter().map(|(name, format)| format!("{name}: {format:?}\n")).collect();
    let text = format!("model file: {fields}\n{types}");
    insta::assert_snapshot!(format!("model_layout_v{FORMAT_VERSION}"), text);
}
