// The run request the page hands the core for a view (core/casevac/methods/run_spec.h): text
// fields scenario, adversary, method, profile (for a method that has profiles), the parameters by
// their table names and seed. The main view, the side-by-side boards and the Compare panel's
// columns all build theirs here. No DOM here: the worker and the node tests import it too.

/// The request of `method` (an entry of the registry's methods, Session.registryJson) under
/// `setting`, an object of the request's fields as text. A setting may hold a profile and
/// parameters the method does not read: they are left out, and so is a parameter that is unset
/// (missing or empty: the profile's own value).
export function runRequest(method, setting) {
  const request = { scenario: setting.scenario, adversary: setting.adversary, method: method.name };
  if (method.profiles.length) request.profile = setting.profile;
  for (const name of method.params) {
    if (setting[name] !== undefined && setting[name] !== '') request[name] = setting[name];
  }
  request.seed = setting.seed;
  return request;
}
