//! [`process!`]: the declaration every process makes — its unit struct, its results document
//! and the [`Process`](super::process::Process) methods that follow from its id, title,
//! description and types — so that a process file holds its inputs and its own `prepare`.
//!
//! ```text
//! process! {
//!     /// Title
//!     ///
//!     /// Description, any number of lines.
//!     Name = "id", Inputs => Results(Outcome), prepare
//! }
//! ```
//! declares `Results { process, ..Outcome }`; `Inputs => Results` names a results type of the
//! process's own. `prepare(&Inputs, &Value, &Limits) -> Result<Box<dyn Prepared>, ProcessError>`
//! gets the parsed inputs, the raw ones and the limits.

macro_rules! process {
    (#[doc = $title:literal] #[doc = $blank:literal] $(#[doc = $line:literal])+
     $name:ident = $id:literal, $inputs:ty => $results:ident($outcome:ty), $prepare:path) => {
        #[doc = concat!("Results document of `", $id, "`: the process and its study's outcome.")]
        #[derive(Debug, Clone, serde::Serialize, utoipa::ToSchema)]
        pub struct $results {
            pub process: String,
            #[serde(flatten)]
            pub outcome: $outcome,
        }

        $crate::processes::declare::process! {
            #[doc = $title] #[doc = $blank] $(#[doc = $line])+
            $name = $id, $inputs => $results, $prepare
        }
    };
    (#[doc = $title:literal] #[doc = $blank:literal] $(#[doc = $line:literal])+
     $name:ident = $id:literal, $inputs:ty => $results:ty, $prepare:path) => {
        #[doc = $title]
        #[doc = $blank]
        $(#[doc = $line])+
        pub struct $name;

        impl $crate::processes::process::Process for $name {
            fn id(&self) -> &'static str {
                $id
            }
            fn title(&self) -> &'static str {
                $title.trim()
            }
            fn description(&self) -> &'static str {
                concat!($($line),+).trim()
            }
            fn inputs_schema(&self) -> serde_json::Value {
                $crate::processes::input::json_schema::<$inputs>()
            }
            fn outputs_schema(&self) -> serde_json::Value {
                $crate::processes::input::json_schema::<$results>()
            }
            fn components(&self) -> $crate::processes::process::Components {
                $crate::processes::process::components_of::<$inputs, $results>()
            }
            fn prepare(
                &self,
                inputs: &serde_json::Value,
                limits: &$crate::processes::process::Limits,
            ) -> Result<
                Box<dyn $crate::processes::process::Prepared>,
                $crate::processes::process::ProcessError,
            > {
                let raw: $inputs = $crate::processes::input::parse(inputs)?;
                $prepare(&raw, inputs, limits)
            }
        }
    };
}
pub(crate) use process;
