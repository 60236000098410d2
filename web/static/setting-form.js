// The setting form, built from the module: the scenario menu from the shipped scenario files
// (Session.shippedScenarios) and the editor's custom one, the method and profile menus, one field
// per parameter of the registry's table (Session.registryJson; each field's id is the
// parameter's name) and the method's help. The setting it reads and writes holds a run request's
// fields, each as text (request.mjs makes a method's request of it); an empty field is unset, the
// profile's own value.
const $ = (id) => document.getElementById(id);

const counted = (n, one, many) => `${n} ${n === 1 ? one : many}`;

/// A shipped scenario's menu label, from its file: "paper-5x5 (5x5, 1 casualty, 1 patrol)".
export function scenarioLabel(name, scenario) {
  const { size, rewards, adversaries } = scenario;
  return `${name} (${size}x${size}, ${counted(rewards.length, 'casualty', 'casualties')}, ${counted(adversaries.length, 'patrol', 'patrols')})`;
}

// The input of a parameter row ({name, label, help, kind, min, max}), in its label.
function parameterField(param) {
  const label = document.createElement('label');
  const input = Object.assign(document.createElement('input'), { id: param.name, title: param.help });
  if (param.kind === 'switch') {
    input.type = 'checkbox';
    label.className = 'switch';
    label.append(input, ` ${param.label}`);
    return label;
  }
  if (param.kind === 'seed') {
    Object.assign(input, { type: 'text', inputMode: 'numeric', pattern: '[0-9]+' });
  } else {
    Object.assign(input, { type: 'number', min: param.min, step: param.kind === 'count' ? 1 : 'any' });
    if (param.kind === 'count') input.max = param.max;
  }
  const help = Object.assign(document.createElement('small'), {
    id: `${param.name}-help`, className: 'field-help', textContent: 'empty: the profile\'s own',
  });
  input.setAttribute('aria-describedby', help.id);
  label.append(`${param.label} `, input, help);
  return label;
}

const paragraph = (text) => Object.assign(document.createElement('p'), { textContent: text });

export class SettingForm {
  /// `registry`: the module's; `scenarios`: the shipped ones in menu order, [{name, scenario}]
  /// (the file's JSON, parsed).
  constructor(registry, scenarios) {
    this.registry = registry;
    this.params = registry.params;
    this.profile = registry.profiles[0].name;  // the last one chosen, kept while a method has none
    const scenarioMenu = $('scenario');
    for (const { name, scenario } of scenarios) scenarioMenu.add(new Option(scenarioLabel(name, scenario), name));
    scenarioMenu.add(new Option('Custom (editor)', 'custom'));
    for (const m of registry.methods) $('method').add(new Option(m.label, m.name));
    for (const p of registry.profiles) {
      $('profile').add(Object.assign(new Option(p.caption, p.name), { title: p.help }));
    }
    $('profile').add(Object.assign(new Option('none', ''), { hidden: true }));
    $('seed').closest('label').before(...this.params.map(parameterField));
    $('method').addEventListener('change', () => this.showProfiles());
    $('profile').addEventListener('change', () => { this.profile = $('profile').value; });
  }

  /// The ids of every control that changes the setting.
  get ids() {
    return ['scenario', 'method', 'profile', 'adversary', ...this.params.map((p) => p.name), 'seed'];
  }

  /// The registry's entry of the method `name` (the selected one by default).
  method(name = $('method').value) {
    return this.registry.methods.find((m) => m.name === name);
  }

  /// The form's setting: every field's text, the unset parameters left out.
  read() {
    const setting = {
      scenario: $('scenario').value, adversary: $('adversary').value, method: $('method').value,
      profile: this.profile, seed: $('seed').value.trim(),
    };
    for (const { name, kind } of this.params) {
      const input = $(name);
      const text = kind === 'switch' ? (input.checked ? 'true' : '') : input.value.trim();
      if (text !== '') setting[name] = text;
    }
    return setting;
  }

  /// Shows a setting (a run request's fields, or read()'s): a parameter it does not give is empty.
  write(setting) {
    for (const id of ['scenario', 'adversary', 'method', 'seed']) {
      if (setting[id] !== undefined) $(id).value = setting[id];
    }
    if (setting.profile !== undefined) this.profile = setting.profile;
    for (const { name, kind } of this.params) {
      if (kind === 'switch') $(name).checked = setting[name] === 'true';
      else $(name).value = setting[name] ?? '';
    }
    this.showProfiles();
  }

  /// The profile menu for the selected method: its profiles enabled, or none.
  showProfiles() {
    const offered = this.method()?.profiles ?? [];
    for (const option of $('profile').options) {
      if (option.value === '') option.hidden = offered.length > 0;
      else option.disabled = !offered.includes(option.value);
    }
    $('profile').value = !offered.length ? '' : offered.includes(this.profile) ? this.profile : offered[0];
  }

  /// The controls enabled for the selected method (none while `busy`), its help shown.
  update(busy) {
    const entry = this.method();
    for (const id of ['scenario', 'method', 'adversary', 'seed']) $(id).disabled = busy;
    $('profile').disabled = busy || !entry?.profiles.length;
    for (const { name } of this.params) $(name).disabled = busy || !entry?.params.includes(name);
    const profile = entry?.profiles.length ? $('profile').selectedOptions[0] : null;
    $('profile-help').textContent = profile?.title ?? '';
    const paragraphs = [entry?.profile_help[profile?.value], entry?.guide].filter(Boolean);
    $('method-help').replaceChildren(...paragraphs.map(paragraph));
  }

  /// The fields' placeholders: the value an empty field stands for, by parameter name (null or
  /// missing: not known here).
  setPlaceholders(defaults) {
    for (const { name, kind } of this.params) {
      if (kind !== 'switch') $(name).placeholder = defaults[name] == null ? '' : `${defaults[name]} (default)`;
    }
  }
}
