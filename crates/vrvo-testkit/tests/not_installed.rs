//! A meter without the counting allocator refuses to count, instead of counting zero.

#[test]
#[should_panic(expected = "is not the global allocator")]
fn a_meter_refuses_to_start_without_the_counting_allocator() {
    let _meter = vrvo_testkit::Meter::start();
}
