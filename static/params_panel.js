// The constraint panel: one control per declared tunable of the groups GET /api/params says
// have sliders (those that change a served prediction), defaults and groups from there: the
// page hard-codes none. On/off tunables (unit "bool") are checkboxes; counts ("integer")
// move in whole steps and show whole numbers.

function decimals(step) {
  if (step >= 1) return 0;
  return Math.min(6, Math.ceil(-Math.log10(step)));
}

export class ParamsPanel {
  // onChange(name, value|undefined) runs on every move; undefined means back to the default.
  // groups: [{name, sliders, open}] as /api/params lists them.
  constructor(container, specs, groups, onChange) {
    this.container = container;
    const withSliders = new Set(groups.filter((g) => g.sliders).map((g) => g.name));
    this.open = new Set(groups.filter((g) => g.open).map((g) => g.name));
    this.specs = new Map(specs.filter((s) => withSliders.has(s.group)).map((s) => [s.name, s]));
    this.inputs = new Map();
    this.onChange = onChange;
    this.build();
  }

  build() {
    const groups = new Map();
    for (const spec of this.specs.values()) {
      if (!groups.has(spec.group)) groups.set(spec.group, []);
      groups.get(spec.group).push(spec);
    }
    this.container.replaceChildren();
    for (const [group, specs] of groups) {
      const details = document.createElement('details');
      details.open = this.open.has(group);
      const summary = document.createElement('summary');
      summary.textContent = `${group} (${specs.length})`;
      details.appendChild(summary);
      for (const spec of specs) details.appendChild(this.slider(spec));
      this.container.appendChild(details);
    }
  }

  slider(spec) {
    if (spec.unit === 'bool') return this.checkbox(spec);
    const box = document.createElement('div');
    box.className = 'param';
    const row = document.createElement('div');
    row.className = 'row';
    const name = document.createElement('label');
    name.className = 'name';
    name.textContent = spec.name;
    const id = `param-${spec.name.replace(/[^a-z0-9]/gi, '-')}`;
    name.htmlFor = id;
    const value = document.createElement('span');
    row.append(name, value);
    const input = document.createElement('input');
    input.type = 'range';
    input.id = id;
    input.dataset.param = spec.name;
    input.min = spec.min;
    input.max = spec.max;
    // A default off the slider's grid (min + n * step) would be snapped away by the
    // browser, so such a slider moves freely instead.
    const step = spec.integer ? Math.max(1, Math.round(spec.step || 1)) : spec.step > 0 ? spec.step : (spec.max - spec.min) / 100;
    const offGrid = Math.abs((spec.default - spec.min) / step - Math.round((spec.default - spec.min) / step)) > 1e-6;
    input.step = offGrid && !spec.integer ? 'any' : step;
    input.value = spec.default;
    const doc = document.createElement('div');
    doc.className = 'doc';
    doc.textContent = `${spec.doc} [${spec.min}…${spec.max}${spec.unit ? ' ' + spec.unit : ''}, default ${spec.default}]`;
    const show = () => {
      const v = Number(input.value);
      const text = spec.integer ? String(Math.round(v)) : Number(v.toFixed(Math.max(decimals(step), 2))).toString();
      value.textContent = `${text}${spec.unit ? ' ' + spec.unit : ''}`;
      name.classList.toggle('changed', v !== spec.default);
    };
    input.addEventListener('input', () => {
      show();
      const v = spec.integer ? Math.round(Number(input.value)) : Number(input.value);
      this.onChange(spec.name, v === spec.default ? undefined : v);
    });
    this.inputs.set(spec.name, { input, show });
    show();
    box.append(row, input, doc);
    return box;
  }

  checkbox(spec) {
    const box = document.createElement('div');
    box.className = 'param';
    const row = document.createElement('div');
    row.className = 'row';
    const name = document.createElement('label');
    name.className = 'name';
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.dataset.param = spec.name;
    name.append(input, ` ${spec.name}`);
    const value = document.createElement('span');
    row.append(name, value);
    const doc = document.createElement('div');
    doc.className = 'doc';
    doc.textContent = `${spec.doc} [on/off, default ${spec.default ? 'on' : 'off'}]`;
    const show = () => {
      value.textContent = input.checked ? 'on' : 'off';
      name.classList.toggle('changed', Number(input.checked) !== spec.default);
    };
    input.addEventListener('change', () => {
      show();
      const v = input.checked ? 1 : 0;
      this.onChange(spec.name, v === spec.default ? undefined : v);
    });
    this.inputs.set(spec.name, { input, show, bool: true });
    input.checked = !!spec.default;
    show();
    box.append(row, doc);
    return box;
  }

  // values: {name: value} of the parameters away from their defaults.
  setValues(values) {
    for (const [name, { input, show, bool }] of this.inputs) {
      const v = name in values ? values[name] : this.specs.get(name).default;
      if (bool) input.checked = !!v; else input.value = v;
      show();
    }
  }

  knows(name) { return this.specs.has(name); }
}
