//! Tests of model edits.
