// node optimum.mjs SCENARIO.json: the scenario's exact optimum, through the casevac npm package.
import { readFileSync } from 'node:fs';
import createCasevac from 'casevac';

const casevac = await createCasevac();
const session = new casevac.Session();
const loaded = session.load(readFileSync(process.argv[2], 'utf8'));
if (loaded.error) throw new Error(loaded.error);
const { value: optimum } = session.optimum();
console.log(`optimum ${optimum.expected_return} over ${optimum.states} states`);
session.delete();
